//! `headmotion info`: what a rig holds (parts, triangles, shapes) and which
//! of the 46 canonical shapes it lacks.

use super::common::load_head;
use super::exit::Failure;
use clap::Args;
use headmotion::face::{Attach, SHAPE_NAMES};
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Rig to describe (default: the bundled head).
    #[arg(long)]
    pub head: Option<PathBuf>,
}

fn mm(v: glam::Vec3) -> String {
    format!("({:.1}, {:.1}, {:.1}) mm", v.x * 1e3, v.y * 1e3, v.z * 1e3)
}

pub fn run(a: InfoArgs) -> Result<(), Failure> {
    let rig = load_head(a.head.as_deref())?;
    let (lo, hi) = rig.bounds();
    println!(
        "rig: {}",
        a.head
            .as_deref()
            .map_or("the bundled head (assets/head.glb)".to_string(), |p| p
                .display()
                .to_string())
    );
    println!("parts: {}", rig.parts.len());
    for p in &rig.parts {
        let moves = match p.attach {
            Attach::Static => "stays still".to_string(),
            Attach::Head => "turns with the head".to_string(),
            Attach::Eye { centre } => format!("an eye, turns with the gaze about {}", mm(centre)),
        };
        println!(
            "  {}: {} vertices, {} triangles, {} morph targets; {moves}",
            if p.name.is_empty() {
                "(unnamed)"
            } else {
                &p.name
            },
            p.positions.len(),
            p.indices.len() / 3,
            p.targets.len()
        );
    }
    println!("triangles: {}", rig.triangle_count());
    println!(
        "size: {:.0} x {:.0} x {:.0} mm (from {} to {})",
        (hi.x - lo.x) * 1e3,
        (hi.y - lo.y) * 1e3,
        (hi.z - lo.z) * 1e3,
        mm(lo),
        mm(hi)
    );
    println!("neck pivot: {}", mm(rig.pivot));
    println!(
        "camera: at {}, vertical field of view {:.1} degrees",
        mm(rig.camera.position),
        rig.camera.yfov.to_degrees()
    );
    let map = headmotion::face::ShapeMap::new(&rig.shape_names);
    println!(
        "shapes ({}), each with the canonical shapes it shows:",
        rig.shape_names.len()
    );
    let mut unmapped = Vec::new();
    for (name, sources) in rig.shape_names.iter().zip(&map.sources) {
        if sources.is_empty() {
            unmapped.push(name.as_str());
            continue;
        }
        let canonical: Vec<&str> = sources.iter().map(|i| SHAPE_NAMES[*i]).collect();
        if canonical.len() == 1 && canonical[0] == name {
            println!("  {name}");
        } else {
            println!("  {name} -> {}", canonical.join(", "));
        }
    }
    if unmapped.is_empty() {
        println!("every shape of the rig maps to the canonical set");
    } else {
        println!(
            "shapes that match no canonical name ({}), never driven: {}",
            unmapped.len(),
            unmapped.join(", ")
        );
    }
    let missing: Vec<&str> = map.missing.iter().map(|i| SHAPE_NAMES[*i]).collect();
    if missing.is_empty() {
        println!("all 46 canonical shapes are present");
    } else {
        println!(
            "canonical shapes the rig lacks ({} of 46), ignored when rendering: {}",
            missing.len(),
            missing.join(", ")
        );
    }
    Ok(())
}
