//! Where a world the simulator refuses points in the scenario file: each [`SimError`] at the
//! setting that brought it in (the robot's link, joint or tool keys, an object's entry or the
//! fixture that holds it, the URDF or SRDF key), with its diagnostic code; and the program's
//! gripper widths checked against the robot's gripper (E0421).

use taskgram_language::{Diagnostic, Source};
use taskgram_sim::{InitialJoints, Sim, SimError};

use super::{LoadError, Scenario, span_of};
use crate::vocab;

impl Scenario {
    /// Every `gripper` servo's width within what the robot's gripper reaches
    /// ([`Sim::gripper_width_range`]), each one outside it an E0421 at its `width`.
    pub(super) fn check_gripper_widths(&self, sim: &Sim) -> Result<(), LoadError> {
        let mut diagnostics = Vec::new();
        for (task, plan) in self.program.tasks.iter().zip(&self.plans.tasks) {
            let Some(vocab::Strategy::Gripper { width_m, .. }) = plan.strategy else {
                continue;
            };
            let taskgram_language::TaskKind::Primitive(call) = &task.kind else {
                continue;
            };
            let span = call
                .args
                .iter()
                .find(|a| a.key.as_ref().is_none_or(|k| k.text == "width"))
                .map_or(call.span, |a| a.span);
            let message = match sim.gripper_width_range() {
                None => format!(
                    "task `{}` drives a gripper, but the robot has none (no prismatic finger, \
                     nor one revolute jaw off the tool's chain, beyond its sensor link)",
                    task.name
                ),
                Some([narrowest, widest]) if width_m < narrowest || width_m > widest => format!(
                    "the robot's gripper cannot open to {width_m} m: its joints' limits allow \
                     {narrowest:.4} to {widest:.4} m"
                ),
                Some(_) => continue,
            };
            diagnostics.push(Diagnostic::error("E0421", span, message));
        }
        LoadError::unless_empty(&self.program_source, diagnostics)
    }

    pub(super) fn sim_error(&self, e: &SimError) -> LoadError {
        let world = &self.file.world;
        // Where an object comes from: its `[[world.objects]]` entry, or the fixture whose
        // URDF has its link.
        let place = |name: &str| -> Vec<String> {
            if let Some(i) = world.objects.iter().position(|o| o.name == name) {
                return vec!["world".into(), "objects".into(), i.to_string()];
            }
            match world
                .fixtures
                .iter()
                .position(|f| f.objects().iter().any(|o| o.name == name))
            {
                Some(i) => vec!["world".into(), "fixtures".into(), i.to_string()],
                None => vec!["world".into(), "objects".into()],
            }
        };
        let objects = |name: &str| {
            world
                .objects
                .iter()
                .position(|o| o.name == name)
                .map(|i| i.to_string())
        };
        let (path, code, message): (Vec<String>, &'static str, String) = match e {
            SimError::UnknownLink { role, .. } => (
                vec!["world".into(), "robot".into(), format!("{role}_link")],
                "E0421",
                e.to_string(),
            ),
            SimError::JointCount {
                what: "robot.posture",
                ..
            } => (
                vec!["world".into(), "robot".into(), "posture".into()],
                "E0421",
                e.to_string(),
            ),
            SimError::UnknownJoint { .. } | SimError::JointCount { .. } => (
                vec!["world".into(), "robot".into(), "initial_joints".into()],
                "E0421",
                e.to_string(),
            ),
            SimError::JointOutOfLimits {
                index, joint_name, ..
            } => {
                let key = match &self.file.world.robot.initial_joints {
                    InitialJoints::Named(_) => joint_name.clone(),
                    InitialJoints::Ordered(_) => index.to_string(),
                };
                (
                    vec!["world".into(), "robot".into(), "initial_joints".into(), key],
                    "E0421",
                    e.to_string(),
                )
            }
            SimError::ToolMount { key, .. } => (
                vec!["world".into(), "robot".into(), "tool".into(), (*key).into()],
                "E0421",
                e.to_string(),
            ),
            SimError::SensorNotOnToolChain { .. } => (
                vec!["world".into(), "robot".into(), "sensor_link".into()],
                "E0421",
                e.to_string(),
            ),
            SimError::StartOverlap {
                other,
                other_is_object,
                ..
            } => {
                let p = if *other_is_object {
                    place(other)
                } else {
                    vec!["world".into(), "robot".into(), "initial_joints".into()]
                };
                (p, "E0422", e.to_string())
            }
            SimError::ObjectMesh { object, .. } => {
                let mut p = place(object);
                if p[1] == "objects" {
                    p.extend(["shape".into(), "mesh".into(), "file".into()]);
                }
                (p, "E0423", e.to_string())
            }
            SimError::DuplicateObject { object } => (place(object), "E0411", e.to_string()),
            SimError::Srdf { .. } => (
                vec!["world".into(), "robot".into(), "srdf".into()],
                "E0420",
                format!("cannot use the robot's SRDF: {e}"),
            ),
            SimError::InvalidSpec {
                field,
                message: detail,
            } => {
                // `objects[NAME].FIELD` for an object, `robot.urdf` for the robot itself.
                let object = field
                    .strip_prefix("objects[")
                    .and_then(|f| f.split_once("]."));
                let p = match (object, field.as_str()) {
                    (Some((name, f)), _) => {
                        let mut p = vec!["world".to_string(), "objects".into()];
                        if let Some(i) = objects(name) {
                            p.push(i);
                            p.extend(f.split('.').map(String::from));
                        }
                        p
                    }
                    (None, "robot.urdf") => {
                        let urdf = self.dir().join(&self.file.world.robot.urdf);
                        return self.sim_error_at(
                            &["world", "robot", "urdf"],
                            "E0420",
                            format!("cannot load the robot: {}: {detail}", urdf.display()),
                        );
                    }
                    (None, f) => std::iter::once("world")
                        .chain(f.split('.'))
                        .map(String::from)
                        .collect(),
                };
                (p, "E0410", e.to_string())
            }
            // Reading, parsing and checking the URDF and its meshes.
            _ => (
                vec!["world".into(), "robot".into(), "urdf".into()],
                "E0420",
                format!("cannot load the robot: {e}"),
            ),
        };
        let keys: Vec<&str> = path.iter().map(String::as_str).collect();
        self.sim_error_at(&keys, code, message)
    }

    /// An error at the most specific place of `path` that exists in the file (a setting
    /// left at its default has none).
    fn sim_error_at(&self, path: &[&str], code: &'static str, message: String) -> LoadError {
        let source = Source::new(self.path.display().to_string(), self.text.clone());
        let span = (0..=path.len())
            .rev()
            .find_map(|n| span_of(&self.text, &path[..n]))
            .unwrap_or_default();
        LoadError::at(&source, span, code, message)
    }
}
