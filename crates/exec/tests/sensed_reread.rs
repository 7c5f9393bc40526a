//! `Sensed::reread`, the 1 kHz loop's reading of the sensors into the buffers of the last
//! tick, gives what a fresh `Sensed::read` gives, tick for tick, through a run where the
//! contacts come and go: the gripper's fingers close on the peg, the held peg is carried and
//! touches the fixture (`scenarios/peg-in-hole/nominal.toml`).

use std::path::Path;

use taskgram_exec::eval::Sensed;
use taskgram_exec::{NoRecorder, Run, RunOptions, Scenario};

#[test]
fn rereading_into_the_last_ticks_buffers_reads_what_a_fresh_read_does() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/peg-in-hole/nominal.toml");
    let sc = Scenario::load(&path).expect("the bundled scenario loads");
    let sim = sc.build_sim().expect("its world builds");
    let opts = RunOptions {
        log_every: 0,
        stop: None,
        keep_samples: false,
    };
    let mut run = Run::start(&sc, sim, &mut NoRecorder, opts);
    let mut reread = Sensed::read(run.sim());
    let (mut ticks, mut with_contacts, mut with_fingers, mut changes) = (0, 0, 0, 0);
    let mut last_counts = (0, 0);
    while run.tick(&mut NoRecorder).is_none() {
        reread.reread(run.sim());
        let fresh = Sensed::read(run.sim());
        // `Sensed` holds no float it computes itself: the two must agree to the bit.
        assert_eq!(
            format!("{reread:?}"),
            format!("{fresh:?}"),
            "tick {}",
            fresh.tick
        );
        ticks += 1;
        with_contacts += usize::from(!fresh.contacts.is_empty());
        with_fingers += usize::from(!fresh.fingers.is_empty());
        let counts = (fresh.contacts.len(), fresh.fingers.len());
        changes += usize::from(counts != last_counts);
        last_counts = counts;
    }
    // The run exercised what the buffers are reused for: contacts present, absent and
    // changing in number.
    assert!(ticks > 1000, "{ticks} ticks");
    assert!(
        with_contacts > 100 && with_fingers > 100,
        "{with_contacts} {with_fingers}"
    );
    assert!(changes >= 2, "the contacts changed {changes} times");
}
