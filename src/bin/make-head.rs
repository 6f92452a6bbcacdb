//! Writes the bundled head, `assets/head.glb` (or the path given).

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/head.glb".to_string());
    let head = headmotion::headgen::build_head();
    let bytes = headmotion::headgen::head_glb(&head);
    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&out, &bytes)?;
    let tris = head.mesh.indices.len() / 3;
    eprintln!(
        "{out}: {} bytes, head {} vertices, {tris} triangles, {} blendshapes",
        bytes.len(),
        head.mesh.positions.len(),
        head.targets.len()
    );
    Ok(())
}
