//! A made-up run with every kind of geometry, for tests and benchmarks.
//! Deterministic: everything is a function of the tick number.

use crate::{
    Body, BodyKind, EventKind, EventRecord, Geometry, Pose, PredicateRole, PredicateSample,
    ProgramGraph, PropertyVerdict, RunHeader, RunSummary, ServoCommand, Shape, TickSample,
};

/// Number of bodies in [`header`]: five links and two objects.
pub const BODIES: usize = 7;
/// Number of joints in [`header`].
pub const JOINTS: usize = 7;

const IDENTITY: Pose = Pose {
    translation: [0.0; 3],
    rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
};

fn shape(geometry: Geometry) -> Shape {
    Shape {
        body_from_shape: IDENTITY,
        geometry,
    }
}

/// A header with [`BODIES`] bodies covering every geometry kind.
pub fn header(dt_secs: f64) -> RunHeader {
    let link = |name: &str, geometry: Geometry| Body {
        name: name.to_owned(),
        kind: BodyKind::Link,
        shapes: vec![shape(geometry)],
        color: [0.8, 0.5, 0.1, 1.0],
    };
    let tetrahedron = Geometry::Mesh {
        vertices_m: vec![
            [0.0, 0.0, 0.0],
            [0.02, 0.0, 0.0],
            [0.0, 0.02, 0.0],
            [0.0, 0.0, 0.02],
        ],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    let bodies = vec![
        link(
            "base_link",
            Geometry::Cylinder {
                radius_m: 0.08,
                half_height_m: 0.05,
            },
        ),
        link(
            "upper_arm",
            Geometry::Capsule {
                radius_m: 0.05,
                half_height_m: 0.2,
            },
        ),
        link(
            "forearm",
            Geometry::Capsule {
                radius_m: 0.04,
                half_height_m: 0.18,
            },
        ),
        link("wrist", Geometry::Sphere { radius_m: 0.04 }),
        link("tool_link", tetrahedron),
        Body {
            name: "table".to_owned(),
            kind: BodyKind::Object,
            shapes: vec![shape(Geometry::Box {
                half_extents_m: [0.4, 0.6, 0.02],
            })],
            color: [0.4, 0.3, 0.2, 1.0],
        },
        Body {
            name: "ground".to_owned(),
            kind: BodyKind::Object,
            shapes: vec![shape(Geometry::Plane)],
            color: [0.5, 0.5, 0.5, 1.0],
        },
    ];
    let program_text = "task Approach = move_down until contact;\n".to_owned();
    RunHeader {
        scenario_name: "synthetic".to_owned(),
        attachments: vec![
            ("approach.task".to_owned(), program_text.clone()),
            (
                "synthetic.toml".to_owned(),
                "[scenario]\nname = \"synthetic\"\n".to_owned(),
            ),
            ("arm.urdf".to_owned(), "<robot name=\"arm\"/>\n".to_owned()),
        ],
        program_text,
        dt_secs,
        bodies,
        joint_names: (1..=JOINTS).map(|i| format!("joint_{i}")).collect(),
        tool_frame: "tool".to_owned(),
        sensor_frame: "ft_sensor".to_owned(),
        metadata: vec![("seed".to_owned(), "0".to_owned())],
        program_graph: ProgramGraph::default(),
    }
}

/// The sample of tick `tick`: bodies sway, a force ramps up.
pub fn sample(tick: u64, dt_secs: f64) -> TickSample {
    let t = tick as f64 * dt_secs;
    let (s, c) = (t.sin(), t.cos());
    let half = 0.5 * t;
    let pose = |i: usize| Pose {
        translation: [0.1 * i as f64 * c, 0.1 * i as f64 * s, 0.1 * i as f64],
        rotation_xyzw: [0.0, 0.0, half.sin(), half.cos()],
    };
    let force_z = -(t * 5.0).min(10.0);
    TickSample {
        tick,
        time_secs: t,
        body_poses: (0..BODIES).map(|i| Some(pose(i))).collect(),
        tool_pose: pose(BODIES),
        force_sensor_n: [0.1 * s, 0.1 * c, force_z],
        torque_sensor_nm: [0.01 * s, 0.0, 0.0],
        force_world_n: [0.1 * c, 0.1 * s, force_z],
        torque_world_nm: [0.0, 0.01 * s, 0.0],
        joint_positions_rad: (0..JOINTS).map(|j| s * j as f64 * 0.1).collect(),
        joint_velocities_radps: (0..JOINTS).map(|j| c * j as f64 * 0.1).collect(),
        commands: vec![ServoCommand {
            task: "Approach".to_owned(),
            linear_mps: [0.0, 0.0, -0.01],
            angular_radps: [0.0; 3],
        }],
        predicates: vec![
            PredicateSample {
                name: "G_Approach".to_owned(),
                role: PredicateRole::Goal,
                value: force_z <= -5.0,
                margin: -5.0 - force_z,
            },
            PredicateSample {
                name: "I_Approach".to_owned(),
                role: PredicateRole::Invariant,
                value: true,
                margin: 20.0 + force_z,
            },
            PredicateSample {
                name: "contact".to_owned(),
                role: PredicateRole::Condition,
                value: force_z < -1.0,
                margin: -1.0 - force_z,
            },
        ],
        active_tasks: if t < 0.5 {
            vec!["Approach".to_owned()]
        } else {
            vec!["Approach".to_owned(), "Press".to_owned()]
        },
    }
}

/// The events the run emits at `tick`, if any: a start at 0, a condition
/// at 10, a goal at 20 and a broken invariant at 30.
pub fn events(tick: u64, dt_secs: f64) -> Vec<EventRecord> {
    let event = |label: &str, kind: EventKind, subject: &str, detail: &str| EventRecord {
        label: label.to_owned(),
        kind,
        subject: subject.to_owned(),
        tick,
        time_secs: tick as f64 * dt_secs,
        detail: detail.to_owned(),
        decided_by: String::new(),
        margin: None,
    };
    match tick {
        0 => vec![event("C_Approach", EventKind::Start, "Approach", "")],
        10 => vec![event(
            "contact",
            EventKind::ConditionTrue,
            "contact",
            "margin 0.2 N",
        )],
        20 => vec![event("G_Approach", EventKind::Goal, "Approach", "")],
        30 => vec![EventRecord {
            decided_by: "f < 20".to_owned(),
            margin: Some(-0.5),
            ..event(
                "¬I_Press",
                EventKind::InvariantBroken,
                "Press",
                "f < 20 broke: f = 20.5 N (margin -0.5)",
            )
        }],
        _ => Vec::new(),
    }
}

/// The summary of a run of `ticks` ticks.
pub fn summary(ticks: u64, dt_secs: f64) -> RunSummary {
    RunSummary {
        outcome: "failure".to_owned(),
        member: true,
        ticks,
        sim_secs: ticks as f64 * dt_secs,
        error: None,
        properties: vec![PropertyVerdict {
            name: "press_after_approach".to_owned(),
            formula: "always (C_Press -> once G_Approach)".to_owned(),
            holds: true,
        }],
    }
}

/// Drives `recorder` through a whole run of `ticks` ticks, logging every
/// `log_every`-th tick (events are always recorded), without `finish`.
pub fn drive(
    recorder: &mut dyn crate::Recorder,
    ticks: u64,
    dt_secs: f64,
    log_every: u64,
) -> Result<Vec<EventRecord>, crate::RecordError> {
    recorder.begin(&header(dt_secs))?;
    let mut written = Vec::new();
    for tick in 0..ticks {
        for event in events(tick, dt_secs) {
            recorder.event(&event)?;
            written.push(event);
        }
        if tick % log_every.max(1) == 0 {
            recorder.tick(&sample(tick, dt_secs))?;
        }
    }
    Ok(written)
}
