//! Measures audio decoding alone: for each file, the time to decode it to
//! mono samples in blocks (as `synth` and `render` stream it), as a multiple
//! of real time, and the process's peak resident memory after it. A
//! benchmark to read (`scripts/bench-audio.sh` makes one-hour files of each
//! format and runs it), not a test.

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() -> anyhow::Result<()> {
    for path in std::env::args().skip(1) {
        let start = std::time::Instant::now();
        let mut stream = headmotion::audio::AudioStream::open(std::path::Path::new(&path))?;
        let samples = stream.for_each_block(|_| {})?;
        let secs = start.elapsed().as_secs_f64();
        let audio = samples as f64 / stream.rate() as f64;
        println!(
            "{path}: {audio:.0} s of audio at {} Hz decoded in {secs:.2} s = {:.0}x real time; peak RSS {:.0} MiB",
            stream.rate(),
            audio / secs.max(1e-9),
            peak_rss_mib()
        );
    }
    Ok(())
}
