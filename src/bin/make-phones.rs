//! Builds the bundled phone recogniser files from the CMU Sphinx US-English
//! model (Debian package `pocketsphinx-en-us`):
//! `assets/phones/en-us.bin` (base-phone HMMs and the phone bigram) and
//! `assets/phones/cmudict.txt.gz` (first pronunciation of every word), and,
//! given a CMU dictionary that keeps the stress digits (`cmudict.dict` of
//! the cmudict project, for instance from the `cmudict` Python package,
//! version 1.1.3), `assets/phones/stress.txt.gz` (the stress of each
//! word's vowels).
//!
//! `make-phones [SPHINX_DIR] [OUT_DIR] [STRESSED_CMUDICT]`, by default
//! `/usr/share/pocketsphinx/model/en-us`, `assets/phones` and no stress
//! table.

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
    if let Some(stressed) = args.next() {
        let stress = headmotion::phones::build_stress(&src, &PathBuf::from(stressed))?;
        std::fs::write(out.join("stress.txt.gz"), &stress)?;
        eprintln!("{}: stress table {} bytes", out.display(), stress.len());
    }
    eprintln!(
        "{}: phone model {} bytes, dictionary {} bytes",
        out.display(),
        model.len(),
        dict.len()
    );
    Ok(())
}
