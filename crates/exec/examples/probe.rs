//! Print force and position samples of a scenario run (a tuning aid):
//! `cargo run --release -p taskgram-exec --example probe -- SCENARIO [FROM_SECS] [TO_SECS] [EVERY]`
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = taskgram_exec::Scenario::load(std::path::Path::new(&args[1])).expect("scenario");
    let from: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let to: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(f64::MAX);
    let every: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(10);
    let r =
        taskgram_exec::run(&sc, &mut taskgram_exec::NoRecorder, &Default::default()).expect("run");
    for (i, s) in r.stats.samples.iter().enumerate() {
        if s.time_secs >= from && s.time_secs <= to && i % every == 0 {
            println!(
                "{:7.3} {:>6} f=[{:7.2} {:7.2} {:7.2}] p=[{:.4} {:.4} {:.4}] {:?}",
                s.time_secs,
                s.tasks.join(","),
                s.force_world_n[0],
                s.force_world_n[1],
                s.force_world_n[2],
                s.tool_position[0],
                s.tool_position[1],
                s.tool_position[2],
                s.contacts
            );
        }
    }
    println!("{:?}", r.trace());
}
