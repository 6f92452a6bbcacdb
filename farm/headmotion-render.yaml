# Open Job Description job template: renders a speech recording with
# headmotion in contiguous frame chunks (one task per chunk, any number of
# workers), then encodes the frames and the audio into a video.
#
# Locally:   openjd run farm/headmotion-render.yaml --step Render \
#              -p Audio=assets/sample.wav -p OutDir=out/farm -p Frames=0-239
#            openjd run farm/headmotion-render.yaml --step Encode -p ...
# Deadline Cloud: submit this file as the job template (deadline bundle
#   submit, or the Deadline Cloud monitor), with the same parameters.
# Every task is deterministic: a chunk's frames are byte-identical to the
# same frames of a full render on any worker, so failed chunks can rerun.
specificationVersion: 'jobtemplate-2023-09'
extensions:
- TASK_CHUNKING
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
- name: Frames
  type: STRING
  description: The frames to render, A-B inclusive (e.g. 0-239), or a list 0-99,200-299.
  default: '0-239'
- name: ChunkSize
  type: INT
  description: Frames per task (contiguous).
  default: 60
  minValue: 1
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
    - name: Frame
      type: CHUNK[INT]
      range: '{{Param.Frames}}'
      chunks:
        defaultTaskCount: '{{Param.ChunkSize}}'
        rangeConstraint: CONTIGUOUS
  script:
    actions:
      onRun:
        command: '{{Param.Headmotion}}'
        args:
        - render
        - '{{Param.Audio}}'
        - -o
        - '{{Param.OutDir}}'
        - --frames
        - '{{Task.Param.Frame}}'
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
        command: ffmpeg
        args:
        - -hide_banner
        - -loglevel
        - error
        - -y
        - -framerate
        - '{{Param.Fps}}'
        - -start_number
        - '0'
        - -i
        - '{{Param.OutDir}}/frame_%06d.png'
        - -i
        - '{{Param.Audio}}'
        - -map
        - 0:v
        - -map
        - 1:a
        - -c:v
        - libx264
        - -pix_fmt
        - yuv420p
        - -vf
        - pad=ceil(iw/2)*2:ceil(ih/2)*2
        - -c:a
        - aac
        - -shortest
        - '{{Param.OutDir}}/{{Param.Video}}'
