//! `taskgram bench --quick` runs every section on small inputs and prints its tables. The
//! figures themselves are wall-clock times and are not asserted: only that each section ran
//! the right work (the nominal trace, the slide in contact, the long traces, the children).

use std::path::Path;
use std::process::Command;

#[test]
fn bench_quick_prints_every_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new(env!("CARGO_BIN_EXE_taskgram"))
        .current_dir(&root)
        .args(["bench", "--quick"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "stdout:\n{stdout}\nstderr:\n{stderr}");
    for header in [
        "## tick:",
        "## record:",
        "## solver:",
        "## analysis: generated programs",
        "## analysis: `check` on long traces",
        "## analysis: the paper's program",
        "## memory:",
        "## arms:",
        "## targets:",
    ] {
        assert!(stdout.contains(header), "no `{header}` in:\n{stdout}");
    }
    // tick: the nominal run, its slide R touching the table on every tick.
    assert!(stdout.contains("trace C_P G_P C_Q G_Q C_R G_R"), "{stdout}");
    let r = stdout
        .lines()
        .find(|l| l.starts_with("| R |"))
        .expect("a row for the slide R");
    let contact: Vec<&str> = r.split('|').nth(2).unwrap().trim().split(" / ").collect();
    assert_eq!(contact[0], contact[1], "R in contact on every tick: {r}");
    // record: off and both recording settings, with files written.
    assert!(stdout.contains("| off |"), "{stdout}");
    assert!(
        stdout.contains("`--mcap --rrd --log-every 1` |"),
        "{stdout}"
    );
    // arms: the Panda now and before issue 19, the xArm7 and the UR5 each reach the success
    // trace; the targets table has a row for each figure with a target.
    for arm in [
        "| Panda | before issue 19: meshes, 4 × 1 iterations, no SRDF | C_P G_P C_Q G_Q C_R G_R | met |",
        "| Panda | as bundled | C_P G_P C_Q G_Q C_R G_R | met |",
        "| xArm7 | as bundled | C_P G_P C_Q G_Q C_R G_R | met |",
        "| UR5 | as bundled | C_P G_P C_Q G_Q C_R G_R | met |",
    ] {
        assert!(stdout.contains(arm), "no `{arm}` in:\n{stdout}");
    }
    let targets = stdout.split("## targets:").nth(1).unwrap_or("");
    assert_eq!(targets.matches("(issue 1").count(), 5, "{targets}");
    // solver: the default setting (one substep) meets the expected trace.
    assert!(
        stdout.contains("| 1 (default) | C_P G_P C_Q G_Q C_R G_R | met |"),
        "{stdout}"
    );
    // analysis: the generated programs and the bundled recursive program's long traces.
    assert!(stdout.contains("\n| 100 | "), "{stdout}");
    assert!(
        stdout.contains("| search/search.task | 1000 |")
            || stdout.contains("| search/search.task | 100"),
        "{stdout}"
    );
    assert!(stdout.contains("finite languages"), "{stdout}");
    // verify of the paper's program: ten properties, one of which (`eventually success`)
    // does not hold, so the process exits 1; traces exits 0.
    assert!(
        stdout.contains("| `verify` of 10 properties | 1 | "),
        "{stdout}"
    );
    assert!(stdout.contains("| `traces` | 0 | "), "{stdout}");
    // memory: three children ran the hold program for 2000 ticks.
    assert_eq!(stdout.matches("| 2000 | ").count(), 3, "{stdout}");
    // Progress went to stderr.
    assert!(stderr.contains("[memory]"), "{stderr}");
}
