//! The figure-1 run in rerun's web viewer, in headless Chromium: `tests/viewers/screenshot`
//! serves the recording, waits until the views are drawn and fails when the 3D view is
//! still the uniform loading screen. Skipped, with a message, where Chromium, node, the
//! npm packages or the rerun viewer are missing (CI has none of them); see
//! `tests/viewers/README.md` to install them.

use std::path::Path;
use std::process::Command;

/// What `screenshot` exits with when a tool it needs is missing.
const SKIP: i32 = 77;

#[test]
fn the_figure_1_recording_is_drawn_in_the_web_viewer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let script = root.join("tests/viewers/screenshot");
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("fig1.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .arg("run")
        .arg(root.join("scenarios/paper-fig1/nominal.toml"))
        .arg("--rrd")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let shots = dir.path().join("shots");
    let run = match Command::new("bash")
        .arg(&script)
        .arg(&rrd)
        .arg(&shots)
        .output()
    {
        Ok(run) => run,
        Err(e) => {
            eprintln!("skipped: cannot run bash: {e}");
            return;
        }
    };
    let stderr = String::from_utf8_lossy(&run.stderr);
    if run.status.code() == Some(SKIP) {
        eprintln!("skipped: {}", stderr.trim());
        return;
    }
    assert!(run.status.success(), "screenshot failed:\n{stderr}");
    let png = shots.join("viewer.png");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.lines().any(|l| Path::new(l) == png), "{stdout}");
    // A PNG of the whole window: the signature, then IHDR's width and height.
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (1600, 1000), "window size");
}
