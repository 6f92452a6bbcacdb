//! Writes the bundled assets: the head (`assets/head.glb`), converted from
//! the ICT-FaceKit archive, and the sample head track
//! (`assets/sample-track.csv`, beside it).
//!
//!     make-head [ARCHIVE [OUT.glb [--whole]]]
//!
//! ARCHIVE defaults to `../shared/data/ict-facekit/ict-facekit-light.tar.gz`.
//! `--whole` keeps the triangles no view sees (for comparison).

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let archive = args
        .next()
        .unwrap_or_else(|| headmotion::headkit::KIT_ARCHIVE.to_string());
    let out = args.next().unwrap_or_else(|| "assets/head.glb".to_string());
    let kit = headmotion::headkit::read_kit(std::path::Path::new(&archive))
        .map_err(anyhow::Error::msg)?;
    let bytes = if args.next().as_deref() == Some("--whole") {
        headmotion::headkit::build_glb_whole(&kit)
    } else {
        headmotion::headkit::build_glb(&kit)
    }
    .map_err(anyhow::Error::msg)?;
    let dir = std::path::Path::new(&out)
        .parent()
        .unwrap_or(std::path::Path::new("."));
    std::fs::create_dir_all(dir)?;
    std::fs::write(&out, &bytes)?;
    let rig = headmotion::face::load::load_gltf_bytes(&bytes, std::path::Path::new(&out))?;
    eprintln!(
        "{out}: {} bytes, {} parts, {} triangles, {} shapes",
        bytes.len(),
        rig.parts.len(),
        rig.triangle_count(),
        rig.shape_names.len()
    );
    // The sample track: 4 s at 30 samples/s of the benchmark's moving head
    // (turns, speech-like jaw, blinks, gaze), resampled to 120 fps on render.
    use headmotion::shapes::Shape;
    let shapes = [
        Shape::JawDrop,
        Shape::LipsPart,
        Shape::LipCornerPullerL,
        Shape::LipCornerPullerR,
        Shape::BlinkL,
        Shape::BlinkR,
    ];
    let mut csv = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "time_s",
        "pitch_deg",
        "yaw_deg",
        "roll_deg",
        "gaze_yaw_deg",
        "gaze_pitch_deg",
    ];
    header.extend(shapes.map(Shape::name));
    csv.write_record(&header)?;
    for i in 0..=120 {
        let t = i as f64 / 30.0;
        let f = headmotion::render::bench::moving_frame(t);
        let mut row = vec![format!("{t:.5}")];
        row.extend(
            [f.pose.pitch, f.pose.yaw, f.pose.roll, f.gaze.0, f.gaze.1].map(|v| format!("{v:.4}")),
        );
        for s in shapes {
            row.push(format!("{:.4}", f.weights[s]));
        }
        csv.write_record(&row)?;
    }
    let csv = csv.into_inner()?;
    let track = dir.join("sample-track.csv");
    std::fs::write(&track, csv)?;
    eprintln!("{}: 4 s sample track", track.display());
    Ok(())
}
