# Open Job Description job template: renders a speech recording with
# headmotion, the whole clip whatever its length, in Parts tasks of
# contiguous frames (`render --part I/N`: each task takes the I-th of N equal
# parts of the frames the audio makes; a part with no frame succeeds), then
# encodes the frames and the audio into a video (`headmotion encode`, the
# same encoder, colour tags and exact frame rate as `render --video`).
#
# Locally:   openjd run farm/headmotion-render.yaml --step Render \
#              -p Audio=assets/sample.wav -p OutDir=out/farm -p Parts=8
#            openjd run farm/headmotion-render.yaml --step Encode -p ...
# Deadline Cloud: submit this file as the job template (deadline bundle
#   submit, or the Deadline Cloud monitor), with the same parameters.
# `headmotion info AUDIO --fps F` tells the clip's frame count in advance.
# Every task is deterministic: a part's frames are byte-identical to the
# same frames of a full render on any worker, so failed tasks can rerun
# (they keep the frames already written: --resume).
specificationVersion: 'jobtemplate-2023-09'
name: headmotion render {{RawParam.Audio}}
parameterDefinitions:
- name: Audio
  type: PATH
  objectType: FILE
  dataFlow: IN
  description: The speech recording (WAV, FLAC, MP3, Ogg, M4A, AIFF, CAF).
- name: OutDir
  type: PATH
  objectType: DIRECTORY
  dataFlow: OUT
  description: Folder for frame_NNNNNN.png and the video.
- name: Parts
  type: INT
  description: Tasks the clip is split into (contiguous frames each); any clip length works.
  default: 8
  minValue: 1
  maxValue: 10000
- name: Headmotion
  type: STRING
  description: The headmotion program to run (a path, or a name on PATH).
  default: headmotion
- name: Size
  type: STRING
  description: Frame size, WIDTHxHEIGHT.
  default: '512x512'
- name: Fps
  type: STRING
  description: Frames per second (120, 24, 24000/1001, 29.97, ...).
  default: '120'
- name: Video
  type: STRING
  description: Name of the video the Encode step writes in OutDir.
  default: 'headmotion.mp4'
steps:
- name: Render
  parameterSpace:
    taskParameterDefinitions:
    - name: Part
      type: INT
      range: '1-{{Param.Parts}}'
  script:
    actions:
      onRun:
        command: '{{Param.Headmotion}}'
        args:
        - render
        - '{{Param.Audio}}'
        - -o
        - '{{Param.OutDir}}'
        - --part
        - '{{Task.Param.Part}}/{{Param.Parts}}'
        - --resume
        - --size
        - '{{Param.Size}}'
        - --fps
        - '{{Param.Fps}}'
        - --progress
        - json
- name: Encode
  dependencies:
  - dependsOn: Render
  script:
    actions:
      onRun:
        command: '{{Param.Headmotion}}'
        args:
        - encode
        - '{{Param.OutDir}}'
        - --audio
        - '{{Param.Audio}}'
        - --fps
        - '{{Param.Fps}}'
        - -o
        - '{{Param.OutDir}}/{{Param.Video}}'
