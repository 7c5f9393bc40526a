//! Protobuf messages of taskgram's own MCAP channels, with their schema.
//!
//! The schema is a file, `proto/taskgram/record.proto` in this crate, read
//! by users and tools alike; `build.rs` compiles it in pure Rust (protox and
//! prost-build, no `protoc`) into the structs below and into the
//! [`FILE_DESCRIPTOR_SET`] that every channel's MCAP schema record carries.
//! Field numbers are fixed in the file, so recordings stay readable when
//! fields are added.
//!
//! Protobuf rather than JSON because Foxglove and rerun's MCAP importer both
//! decode protobuf with the descriptor in the file, while rerun keeps JSON
//! channels only as raw blobs; it is also smaller and cheaper to write.

#![allow(
    // prost-build writes paths such as `::prost::alloc::string::String`.
    unused_qualifications,
    missing_docs
)]

include!(concat!(env!("OUT_DIR"), "/taskgram.rs"));

/// The protobuf package of every message here.
pub const PACKAGE: &str = "taskgram";

/// `record.proto` compiled to an encoded `google.protobuf.FileDescriptorSet`
/// (without comments): the schema data of every taskgram channel.
pub const FILE_DESCRIPTOR_SET: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/taskgram.fds"));

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// The fully qualified names of the messages of [`FILE_DESCRIPTOR_SET`], in
/// the file's order, as MCAP's schema names (`taskgram.Wrench`).
pub fn message_names() -> Vec<String> {
    let set = <prost_types::FileDescriptorSet as prost::Message>::decode(FILE_DESCRIPTOR_SET)
        .expect("build.rs encoded a valid descriptor set");
    set.file
        .iter()
        .flat_map(|file| {
            file.message_type
                .iter()
                .map(move |m| format!("{}.{}", file.package(), m.name()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! The messages keep the wire format of every recording made so far.

    use super::*;
    use prost::{Message, Name};

    fn hex(bytes: &[u8]) -> String {
        bytes.iter().map(|b| format!("{b:02x}")).collect()
    }

    fn v(x: f64) -> Option<Vector3> {
        Some(Vector3 {
            x,
            y: -2.5,
            z: 1e-9,
        })
    }

    /// The expected bytes were written by the hand-numbered prost structs that
    /// `record.proto` replaced: a renumbered, retyped or reordered field changes them.
    #[test]
    fn encodings_are_those_of_the_recordings_made_so_far() {
        let cases: [(&str, Vec<u8>, &str); 7] = [
            (
                "Vector3",
                Vector3 {
                    x: 0.25,
                    y: -2.5,
                    z: 3.0,
                }
                .encode_to_vec(),
                "09000000000000d03f1100000000000004c0190000000000000840",
            ),
            (
                "Wrench",
                Wrench {
                    tick: 1234,
                    time_secs: 1.234,
                    sensor_frame: "ft_sensor".into(),
                    force_sensor_n: v(1.0),
                    torque_sensor_nm: v(2.0),
                    force_world_n: v(3.0),
                    torque_world_nm: v(4.0),
                }
                .encode_to_vec(),
                "08d209115839b4c876bef33f1a0966745f73656e736f72221b09000000000000f03f1100000000000004c01995d626e80b2e113e2a1b0900000000000000401100000000000004c01995d626e80b2e113e321b0900000000000008401100000000000004c01995d626e80b2e113e3a1b0900000000000010401100000000000004c01995d626e80b2e113e",
            ),
            (
                "JointStates",
                JointStates {
                    tick: 7,
                    time_secs: 0.007,
                    name: vec!["shoulder_pan_joint".into(), "elbow_joint".into()],
                    position_rad: vec![0.5, -1.68],
                    velocity_radps: vec![0.0, 0.125],
                }
                .encode_to_vec(),
                "08071179e9263108ac7c3f1a1273686f756c6465725f70616e5f6a6f696e741a0b656c626f775f6a6f696e742210000000000000e03fe17a14ae47e1fabf2a100000000000000000000000000000c03f",
            ),
            (
                "ServoCommand",
                ServoCommand {
                    tick: 99,
                    time_secs: 0.099,
                    task: "Q".into(),
                    linear_mps: v(0.01),
                    angular_radps: v(-0.02),
                }
                .encode_to_vec(),
                "086311f2d24d621058b93f1a0151221b097b14ae47e17a843f1100000000000004c01995d626e80b2e113e2a1b097b14ae47e17a94bf1100000000000004c01995d626e80b2e113e",
            ),
            (
                "PredicateValue",
                PredicateValue {
                    tick: 5,
                    time_secs: 0.005,
                    name: "G_P".into(),
                    role: "goal".into(),
                    value: true,
                    margin: -0.0125,
                }
                .encode_to_vec(),
                "0805117b14ae47e17a743f1a03475f502204676f616c2801319a999999999989bf",
            ),
            (
                "TraceEvent",
                TraceEvent {
                    tick: 812,
                    time_secs: 0.812,
                    label: "¬I_Q".into(),
                    kind: "invariant_broken".into(),
                    subject: "Q".into(),
                    detail: "abs(fx) < 5: margin -0.3".into(),
                    // Fields added later (empty, zero) encode to nothing: old bytes.
                    decided_by: String::new(),
                    margin: 0.0,
                }
                .encode_to_vec(),
                "08ac061196438b6ce7fbe93f1a05c2ac495f512210696e76617269616e745f62726f6b656e2a0151321861627328667829203c20353a206d617267696e202d302e33",
            ),
            (
                "ActiveTasks",
                ActiveTasks {
                    tick: 3,
                    time_secs: 0.003,
                    tasks: vec!["T".into(), "P".into()],
                }
                .encode_to_vec(),
                "080311fa7e6abc7493683f1a01541a0150",
            ),
        ];
        for (name, bytes, expected) in cases {
            assert_eq!(hex(&bytes), expected, "the encoding of {name} changed");
        }
    }

    #[test]
    fn the_descriptor_set_names_every_message_once_with_its_type_name() {
        let names = message_names();
        assert_eq!(
            names,
            [
                Vector3::full_name(),
                Wrench::full_name(),
                JointStates::full_name(),
                ServoCommand::full_name(),
                PredicateValue::full_name(),
                TraceEvent::full_name(),
                ActiveTasks::full_name(),
            ]
        );
        assert!(names.iter().all(|n| n.starts_with("taskgram.")));
    }
}
