//! Print the pose, tilt and yaw of one movable object against the tool, per tick (a tuning aid):
//! `cargo run --release -p taskgram-exec --example diag -- SCENARIO OBJECT [FROM] [TO] [EVERY]`
//! (`DIAG_VERBOSE=1` adds every predicate's margin and every joint's position)
use taskgram_record::{EventRecord, RecordError, Recorder, RunHeader, RunSummary, TickSample};

struct Diag {
    object: String,
    index: usize,
    from: f64,
    to: f64,
    every: u64,
    /// `DIAG_VERBOSE=1`: every predicate's margin and every joint, per printed tick.
    verbose: bool,
}

fn tilt_deg(q: [f64; 4]) -> f64 {
    // z axis of the rotation (x, y, z, w): third column's z component = 1 - 2(x² + y²)
    let [x, y, _, _] = q;
    (1.0 - 2.0 * (x * x + y * y))
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// The yaw of a rotation (x, y, z, w), the URDF's fixed-axis convention, degrees.
fn yaw_deg(q: [f64; 4]) -> f64 {
    let [x, y, z, w] = q;
    (2.0 * (w * z + x * y))
        .atan2(1.0 - 2.0 * (y * y + z * z))
        .to_degrees()
}

impl Recorder for Diag {
    fn begin(&mut self, header: &RunHeader) -> Result<(), RecordError> {
        self.index = header
            .bodies
            .iter()
            .position(|b| b.name == self.object)
            .expect("object");
        println!("joints {:?}", header.joint_names);
        Ok(())
    }
    fn event(&mut self, e: &EventRecord) -> Result<(), RecordError> {
        println!("{:7.3} EVENT {} {}", e.time_secs, e.label, e.detail);
        Ok(())
    }
    fn tick(&mut self, s: &TickSample) -> Result<(), RecordError> {
        if s.time_secs < self.from || s.time_secs > self.to || !s.tick.is_multiple_of(self.every) {
            return Ok(());
        }
        // A body removed by a fault has no pose.
        let Some(Some(p)) = s.body_poses.get(self.index) else {
            return Ok(());
        };
        let t = &s.tool_pose;
        let n = s.joint_positions_rad.len();
        println!(
            "{:7.3} tool=[{:.5} {:.5} {:.5}] tilt_tool={:.2} yaw_tool={:.2} obj=[{:.5} {:.5} {:.5}] tilt_obj={:.2} yaw_obj={:.2} d=[{:+.5} {:+.5} {:+.5}] f=[{:6.2} {:6.2} {:6.2}] tq=[{:6.3} {:6.3} {:6.3}] fingers=[{:.5} {:.5}] {}",
            s.time_secs,
            t.translation[0],
            t.translation[1],
            t.translation[2],
            tilt_deg(t.rotation_xyzw),
            yaw_deg(t.rotation_xyzw),
            p.translation[0],
            p.translation[1],
            p.translation[2],
            tilt_deg(p.rotation_xyzw),
            yaw_deg(p.rotation_xyzw),
            p.translation[0] - t.translation[0],
            p.translation[1] - t.translation[1],
            p.translation[2] - t.translation[2],
            s.force_world_n[0],
            s.force_world_n[1],
            s.force_world_n[2],
            s.torque_world_nm[0],
            s.torque_world_nm[1],
            s.torque_world_nm[2],
            s.joint_positions_rad[n - 2],
            s.joint_positions_rad[n - 1],
            s.active_tasks.join(","),
        );
        if self.verbose {
            let margins: Vec<String> = s
                .predicates
                .iter()
                .map(|p| format!("{}={:+.3}", p.name, p.margin))
                .collect();
            let joints: Vec<String> = s
                .joint_positions_rad
                .iter()
                .map(|q| format!("{q:+.4}"))
                .collect();
            println!(
                "        margins {} joints [{}]",
                margins.join(" "),
                joints.join(" ")
            );
        }
        Ok(())
    }
    fn finish(&mut self, summary: &RunSummary) -> Result<(), RecordError> {
        println!("{summary:?}");
        Ok(())
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = taskgram_exec::Scenario::load(std::path::Path::new(&args[1])).expect("scenario");
    let mut d = Diag {
        object: args[2].clone(),
        index: 0,
        from: args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.0),
        to: args.get(4).and_then(|s| s.parse().ok()).unwrap_or(f64::MAX),
        every: args.get(5).and_then(|s| s.parse().ok()).unwrap_or(20),
        verbose: std::env::var_os("DIAG_VERBOSE").is_some(),
    };
    let r = taskgram_exec::run(&sc, &mut d, &Default::default()).expect("run");
    println!("{:?}", r.trace());
}
