//! Compiles `proto/taskgram/record.proto`, the schemas of taskgram's own
//! MCAP channels, in pure Rust (protox parses it, prost-build writes the
//! structs; no `protoc`), and saves its descriptor set for the recordings'
//! schema records.

fn main() {
    #[cfg(feature = "mcap")]
    compile_schemas();
}

#[cfg(feature = "mcap")]
fn compile_schemas() {
    use prost::Message;

    const PROTO: &str = "proto/taskgram/record.proto";
    println!("cargo:rerun-if-changed={PROTO}");
    let out_dir =
        std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut set = match protox::compile([PROTO], ["proto"]) {
        Ok(set) => set,
        Err(e) => panic!("{PROTO} does not compile: {e:?}"),
    };
    prost_build::Config::new()
        .enable_type_names()
        .compile_fds(set.clone())
        .expect("prost-build writes the messages of the descriptor set");
    // The schema records carry the descriptors without the comments: readers
    // need only names, numbers and types, and every channel's schema holds
    // the whole set.
    for file in &mut set.file {
        file.source_code_info = None;
    }
    std::fs::write(out_dir.join("taskgram.fds"), set.encode_to_vec()).expect("OUT_DIR is writable");
}
