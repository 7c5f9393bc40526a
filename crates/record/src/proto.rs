//! Protobuf messages of taskgram's own MCAP channels, with their schema.
//!
//! The messages are `prost` structs with fixed field numbers, so recordings
//! stay readable when fields are added (foxglove's derive numbers fields by
//! position and promises no stability). The schema is a `FileDescriptorSet`
//! built here by hand from [`MESSAGES`], so no `protoc` is needed; a test
//! checks that every struct's encoding agrees with its descriptor.
//!
//! Protobuf rather than JSON because Foxglove and rerun's MCAP importer both
//! decode protobuf with the descriptor in the file, while rerun keeps JSON
//! channels only as raw blobs; it is also smaller and cheaper to write.

use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// The protobuf package of every message here.
pub const PACKAGE: &str = "taskgram";

#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct Vector3 {
    #[prost(double, tag = "1")]
    pub x: f64,
    #[prost(double, tag = "2")]
    pub y: f64,
    #[prost(double, tag = "3")]
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// `/taskgram/wrench`: the wrist wrench, in the sensor and the world frame.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Wrench {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    /// Name of the sensor frame the `*_sensor_*` fields are in.
    #[prost(string, tag = "3")]
    pub sensor_frame: String,
    #[prost(message, optional, tag = "4")]
    pub force_sensor_n: Option<Vector3>,
    #[prost(message, optional, tag = "5")]
    pub torque_sensor_nm: Option<Vector3>,
    #[prost(message, optional, tag = "6")]
    pub force_world_n: Option<Vector3>,
    #[prost(message, optional, tag = "7")]
    pub torque_world_nm: Option<Vector3>,
}

/// `/taskgram/joint_states`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct JointStates {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    #[prost(string, repeated, tag = "3")]
    pub name: Vec<String>,
    #[prost(double, repeated, tag = "4")]
    pub position_rad: Vec<f64>,
    #[prost(double, repeated, tag = "5")]
    pub velocity_radps: Vec<f64>,
}

/// `/taskgram/command/<task>`: what one running servo commanded.
#[derive(Clone, PartialEq, prost::Message)]
pub struct ServoCommand {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    #[prost(string, tag = "3")]
    pub task: String,
    #[prost(message, optional, tag = "4")]
    pub linear_mps: Option<Vector3>,
    #[prost(message, optional, tag = "5")]
    pub angular_radps: Option<Vector3>,
}

/// `/taskgram/predicate/<name>`: a goal, invariant or condition and its margin.
#[derive(Clone, PartialEq, prost::Message)]
pub struct PredicateValue {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    #[prost(string, tag = "3")]
    pub name: String,
    /// `goal`, `invariant` or `condition`.
    #[prost(string, tag = "4")]
    pub role: String,
    #[prost(bool, tag = "5")]
    pub value: bool,
    #[prost(double, tag = "6")]
    pub margin: f64,
}

/// `/taskgram/events`: one event of the realized trace.
#[derive(Clone, PartialEq, prost::Message)]
pub struct TraceEvent {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    #[prost(string, tag = "3")]
    pub label: String,
    /// [`crate::EventKind::as_str`]; a string so viewers show it as is.
    #[prost(string, tag = "4")]
    pub kind: String,
    #[prost(string, tag = "5")]
    pub subject: String,
    #[prost(string, tag = "6")]
    pub detail: String,
}

/// `/taskgram/active_tasks`: tasks whose servos run, outermost first.
#[derive(Clone, PartialEq, prost::Message)]
pub struct ActiveTasks {
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    #[prost(double, tag = "2")]
    pub time_secs: f64,
    #[prost(string, repeated, tag = "3")]
    pub tasks: Vec<String>,
}

/// A field's protobuf type: a scalar, or a message of this package.
#[derive(Debug, Clone, Copy)]
pub enum FieldType {
    Double,
    Uint64,
    Bool,
    String,
    Message(&'static str),
}

/// One field of a message descriptor: name, number, type, repeated.
pub type FieldSpec = (&'static str, i32, FieldType, bool);

/// The descriptors of the structs above; keep in step with their tags.
pub const MESSAGES: &[(&str, &[FieldSpec])] = {
    use FieldType::*;
    const TIME: [FieldSpec; 2] = [("tick", 1, Uint64, false), ("time_secs", 2, Double, false)];
    &[
        (
            "Vector3",
            &[
                ("x", 1, Double, false),
                ("y", 2, Double, false),
                ("z", 3, Double, false),
            ],
        ),
        (
            "Wrench",
            &[
                TIME[0],
                TIME[1],
                ("sensor_frame", 3, String, false),
                ("force_sensor_n", 4, Message("Vector3"), false),
                ("torque_sensor_nm", 5, Message("Vector3"), false),
                ("force_world_n", 6, Message("Vector3"), false),
                ("torque_world_nm", 7, Message("Vector3"), false),
            ],
        ),
        (
            "JointStates",
            &[
                TIME[0],
                TIME[1],
                ("name", 3, String, true),
                ("position_rad", 4, Double, true),
                ("velocity_radps", 5, Double, true),
            ],
        ),
        (
            "ServoCommand",
            &[
                TIME[0],
                TIME[1],
                ("task", 3, String, false),
                ("linear_mps", 4, Message("Vector3"), false),
                ("angular_radps", 5, Message("Vector3"), false),
            ],
        ),
        (
            "PredicateValue",
            &[
                TIME[0],
                TIME[1],
                ("name", 3, String, false),
                ("role", 4, String, false),
                ("value", 5, Bool, false),
                ("margin", 6, Double, false),
            ],
        ),
        (
            "TraceEvent",
            &[
                TIME[0],
                TIME[1],
                ("label", 3, String, false),
                ("kind", 4, String, false),
                ("subject", 5, String, false),
                ("detail", 6, String, false),
            ],
        ),
        (
            "ActiveTasks",
            &[TIME[0], TIME[1], ("tasks", 3, String, true)],
        ),
    ]
};

/// The descriptor set of every message here, in one file. Each channel's
/// schema carries the whole set; it is a few hundred bytes.
pub fn file_descriptor_set() -> FileDescriptorSet {
    let message_type = MESSAGES
        .iter()
        .map(|(name, fields)| DescriptorProto {
            name: Some((*name).to_owned()),
            field: fields.iter().map(field_descriptor).collect(),
            ..Default::default()
        })
        .collect();
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some("taskgram/record.proto".to_owned()),
            package: Some(PACKAGE.to_owned()),
            syntax: Some("proto3".to_owned()),
            message_type,
            ..Default::default()
        }],
    }
}

fn field_descriptor(&(name, number, ty, repeated): &FieldSpec) -> FieldDescriptorProto {
    let (r#type, type_name) = match ty {
        FieldType::Double => (Type::Double, None),
        FieldType::Uint64 => (Type::Uint64, None),
        FieldType::Bool => (Type::Bool, None),
        FieldType::String => (Type::String, None),
        FieldType::Message(message) => (Type::Message, Some(format!(".{PACKAGE}.{message}"))),
    };
    FieldDescriptorProto {
        name: Some(name.to_owned()),
        number: Some(number),
        label: Some(if repeated {
            Label::Repeated
        } else {
            Label::Optional
        } as i32),
        r#type: Some(r#type as i32),
        type_name,
        json_name: Some(name.to_owned()),
        ..Default::default()
    }
}

/// The schema bytes (an encoded `FileDescriptorSet`) for MCAP.
pub fn schema_data() -> Vec<u8> {
    prost::Message::encode_to_vec(&file_descriptor_set())
}

/// The fully qualified name of one of [`MESSAGES`], as MCAP's schema name.
pub fn full_name(message: &str) -> String {
    format!("{PACKAGE}.{message}")
}

#[cfg(test)]
mod tests {
    //! The hand-written descriptors must agree with the prost tags, or
    //! viewers would decode fields under the wrong names.

    use super::*;
    use prost::Message;

    /// Reads a message's wire format into (field number, wire type) pairs.
    fn wire_fields(bytes: &[u8]) -> Vec<(u32, u32)> {
        let mut buf = bytes;
        let mut out = Vec::new();
        while !buf.is_empty() {
            let key = prost::encoding::decode_varint(&mut buf).expect("key");
            let (number, wire) = ((key >> 3) as u32, (key & 7) as u32);
            match wire {
                0 => {
                    prost::encoding::decode_varint(&mut buf).expect("varint");
                }
                1 => buf = &buf[8..],
                2 => {
                    let len = prost::encoding::decode_varint(&mut buf).expect("len") as usize;
                    buf = &buf[len..];
                }
                other => panic!("unexpected wire type {other}"),
            }
            out.push((number, wire));
        }
        out
    }

    fn expected_wire(ty: FieldType, repeated: bool) -> u32 {
        match (ty, repeated) {
            // Repeated scalars are packed in proto3: length-delimited.
            (_, true) => 2,
            (FieldType::Double, false) => 1,
            (FieldType::Uint64 | FieldType::Bool, false) => 0,
            (FieldType::String | FieldType::Message(_), false) => 2,
        }
    }

    fn check(name: &str, bytes: Vec<u8>) {
        let (_, fields) = MESSAGES
            .iter()
            .find(|(n, _)| *n == name)
            .expect("described");
        let seen = wire_fields(&bytes);
        assert_eq!(seen.len(), fields.len(), "{name}: every field set once");
        for (number, wire) in seen {
            let (field, _, ty, repeated) = fields
                .iter()
                .find(|(_, n, _, _)| *n as u32 == number)
                .unwrap_or_else(|| panic!("{name}: field {number} not in descriptor"));
            assert_eq!(wire, expected_wire(*ty, *repeated), "{name}.{field}");
        }
    }

    #[test]
    fn descriptors_match_prost_encodings() {
        let v = Some(Vector3 {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        });
        check(
            "Vector3",
            Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            }
            .encode_to_vec(),
        );
        check(
            "Wrench",
            Wrench {
                tick: 1,
                time_secs: 1.0,
                sensor_frame: "s".into(),
                force_sensor_n: v,
                torque_sensor_nm: v,
                force_world_n: v,
                torque_world_nm: v,
            }
            .encode_to_vec(),
        );
        check(
            "JointStates",
            JointStates {
                tick: 1,
                time_secs: 1.0,
                name: vec!["j".into()],
                position_rad: vec![1.0],
                velocity_radps: vec![1.0],
            }
            .encode_to_vec(),
        );
        check(
            "ServoCommand",
            ServoCommand {
                tick: 1,
                time_secs: 1.0,
                task: "t".into(),
                linear_mps: v,
                angular_radps: v,
            }
            .encode_to_vec(),
        );
        check(
            "PredicateValue",
            PredicateValue {
                tick: 1,
                time_secs: 1.0,
                name: "G_P".into(),
                role: "goal".into(),
                value: true,
                margin: 1.0,
            }
            .encode_to_vec(),
        );
        check(
            "TraceEvent",
            TraceEvent {
                tick: 1,
                time_secs: 1.0,
                label: "C_P".into(),
                kind: "start".into(),
                subject: "P".into(),
                detail: "d".into(),
            }
            .encode_to_vec(),
        );
        check(
            "ActiveTasks",
            ActiveTasks {
                tick: 1,
                time_secs: 1.0,
                tasks: vec!["P".into()],
            }
            .encode_to_vec(),
        );
    }

    #[test]
    fn descriptor_set_names_every_message_once() {
        let set = file_descriptor_set();
        let names: Vec<_> = set.file[0].message_type.iter().map(|m| m.name()).collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(names.len(), unique.len());
        assert!(!schema_data().is_empty());
    }
}
