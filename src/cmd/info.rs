//! `headmotion info`: what a rig holds (parts, triangles, shapes) and which
//! of the 46 canonical shapes it lacks.

use super::common::load_head;
use super::exit::Failure;
use clap::Args;
use headmotion::face::SHAPE_NAMES;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Rig to describe (default: the bundled head).
    #[arg(long)]
    pub head: Option<PathBuf>,
}

pub fn run(a: InfoArgs) -> Result<(), Failure> {
    let rig = load_head(a.head.as_deref())?;
    let (lo, hi) = rig.bounds();
    println!("parts: {}", rig.parts.len());
    for p in &rig.parts {
        println!(
            "  {:<12} {:?}: {} vertices, {} triangles, {} morph targets",
            p.name,
            p.attach,
            p.positions.len(),
            p.indices.len() / 3,
            p.targets.len()
        );
    }
    println!("triangles: {}", rig.triangle_count());
    println!("bounds: {lo:?} .. {hi:?}");
    println!("pivot: {:?}", rig.pivot);
    println!(
        "camera: {:?}, yfov {:.3} rad",
        rig.camera.position, rig.camera.yfov
    );
    println!(
        "shapes ({}): {}",
        rig.shape_names.len(),
        rig.shape_names.join(", ")
    );
    let map = headmotion::face::ShapeMap::new(&rig.shape_names);
    let missing: Vec<&str> = map.missing.iter().map(|i| SHAPE_NAMES[*i]).collect();
    println!(
        "canonical shapes missing ({}): {}",
        missing.len(),
        missing.join(", ")
    );
    Ok(())
}
