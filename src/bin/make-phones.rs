//! Builds the bundled phone recogniser files from the CMU Sphinx US-English
//! model (Debian package `pocketsphinx-en-us`):
//! `assets/phones/en-us.bin` (base-phone HMMs and the phone bigram) and
//! `assets/phones/cmudict.txt.gz` (first pronunciation of every word).
//!
//! `make-phones [SPHINX_DIR] [OUT_DIR]`, by default
//! `/usr/share/pocketsphinx/model/en-us` and `assets/phones`.

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let src = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "/usr/share/pocketsphinx/model/en-us".into()),
    );
    let out = PathBuf::from(args.next().unwrap_or_else(|| "assets/phones".into()));
    let (model, dict) = headmotion::phones::build_bundled(&src)?;
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("en-us.bin"), &model)?;
    std::fs::write(out.join("cmudict.txt.gz"), &dict)?;
    eprintln!(
        "{}: phone model {} bytes, dictionary {} bytes",
        out.display(),
        model.len(),
        dict.len()
    );
    Ok(())
}
