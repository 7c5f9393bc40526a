//! Compiling a task's `control`: the strategy, its frame and the law of each axis.

use super::{Compiler, bare_call};
use crate::vocab::bind::{Binder, did_you_mean, frame_list, or_list};
use crate::vocab::ir::{AXIS_NAMES, AxisLaw, Strategy, TaskFrame};
use crate::vocab::table::{self, FrameId, LawDef, LawId, StrategyId};
use taskgram_language::Diagnostic;
use taskgram_language::ast::{Call, Name, Value};

impl Compiler<'_> {
    pub(super) fn strategy(&mut self, call: &Call) -> Option<Strategy> {
        let Some(def) = table::strategy(&call.name.text) else {
            let names = || table::STRATEGIES.iter().map(|d| d.name);
            let d = Diagnostic::error(
                "E0302",
                call.name.span,
                format!("unknown control strategy `{}`", call.name.text),
            )
            .with_note(format!(
                "strategies: {}",
                names().collect::<Vec<_>>().join(", ")
            ));
            self.diags.push(did_you_mean(d, &call.name.text, names()));
            return None;
        };
        if def.id != StrategyId::Comply
            && let Some(arg) = call.args.iter().find(|arg| is_free(&arg.value))
        {
            let axis = arg.key.as_ref().map_or("an axis", |k| k.text.as_str());
            let d = Diagnostic::error(
                "E0319",
                arg.span,
                format!("`{}` has no axis to release: `free` is a law of `comply`'s axes", def.name),
            )
            .with_label(format!("`{axis} = free` given to `{}`", def.name))
            .with_note(format!(
                "`{}` owns its axes as a whole; to let an axis go, write the task with `comply`, e.g. `comply(x = offset(0.1), y = hold, z = hold, rz = free)`",
                def.name
            ));
            self.diags.push(d);
            return None;
        }
        let what = format!("`{}`", def.name);
        let before = self.diags.len();
        let mut a = Binder::new(call, &what, def.params, &mut self.diags);
        let s = match def.id {
            StrategyId::MoveTo | StrategyId::MoveBy => {
                let relative = def.id == StrategyId::MoveBy;
                let v = a.numbers(if relative { "delta" } else { "target" }, &mut self.diags);
                let gain = a.number("gain", &mut self.diags);
                let max_speed = a.number("max_speed", &mut self.diags);
                let frame = self.frame(&mut a);
                if frame != TaskFrame::World && !relative {
                    self.err("E0317", call.span, "`move_to` targets are world coordinates; use `move_by` for moves in another frame".into());
                }
                let mut axes: [Option<AxisLaw>; 6] = Default::default();
                for i in 0..3 {
                    axes[i] = Some(AxisLaw::Position {
                        target: v[i],
                        relative,
                        gain,
                        max_speed,
                    });
                    axes[i + 3] = Some(AxisLaw::Hold);
                }
                Strategy::Cartesian {
                    frame,
                    axes,
                    held_if_able: [false, false, false, true, true, true],
                }
            }
            StrategyId::Comply => {
                let frame = self.frame(&mut a);
                let mut axes: [Option<AxisLaw>; 6] = Default::default();
                for (i, axis) in AXIS_NAMES.iter().enumerate() {
                    if let Some(arg) = a.arg(axis) {
                        axes[i] = self
                            .axis_law(&arg.value, axis, i >= 3)
                            .map(|law| measured_in(law, &frame));
                    }
                }
                if AXIS_NAMES.iter().all(|axis| a.arg(axis).is_none()) {
                    self.err(
                        "E0315",
                        call.span,
                        "`comply` needs at least one axis, e.g. `comply(z = force(-10))`".into(),
                    );
                }
                Strategy::Cartesian {
                    frame,
                    axes,
                    held_if_able: [false; 6],
                }
            }
            StrategyId::Hold => Strategy::Cartesian {
                frame: TaskFrame::World,
                axes: std::array::from_fn(|_| Some(AxisLaw::Hold)),
                held_if_able: [true; 6],
            },
            StrategyId::JointMove => Strategy::Joint {
                target: a.numbers("target", &mut self.diags),
                speed: a.number("speed", &mut self.diags),
                gain: a.number("gain", &mut self.diags),
            },
            StrategyId::Gripper => Strategy::Gripper {
                width_m: a.number("width", &mut self.diags),
                force_n: a.number("force", &mut self.diags),
            },
        };
        a.finish(&mut self.diags);
        (self.diags.len() == before).then_some(s)
    }

    /// The `frame` argument: a frame of the table or an object of the world.
    pub(super) fn frame(&mut self, a: &mut Binder<'_>) -> TaskFrame {
        let Some((name, span)) = a.frame(&mut self.diags) else {
            return TaskFrame::World;
        };
        match table::frame(name).map(|f| f.id) {
            Some(FrameId::World) => TaskFrame::World,
            Some(FrameId::Tool) => TaskFrame::Tool,
            Some(FrameId::Start) => TaskFrame::Start,
            Some(FrameId::Object) | None if self.cell.objects.admits(name) => {
                TaskFrame::Object(name.to_string())
            }
            Some(FrameId::Object) | None => {
                let names: Vec<&str> = table::FRAMES
                    .iter()
                    .filter(|f| f.id != FrameId::Object)
                    .map(|f| f.name)
                    .chain(self.cell.names())
                    .collect();
                let d = Diagnostic::error("E0317", span, format!("unknown frame `{name}`"))
                    .with_label("neither a frame nor an object of the scenario's world")
                    .with_note(format!("`frame` must be {}", frame_list()));
                let d = d.with_note(format!("objects: {}", self.cell.names().join(", ")));
                self.diags.push(did_you_mean(d, name, names));
                TaskFrame::World
            }
        }
    }

    /// The law of one axis; `rotation` for rx, ry, rz, whose parameters have units (and
    /// defaults) of their own.
    pub(super) fn axis_law(&mut self, v: &Value, axis: &str, rotation: bool) -> Option<AxisLaw> {
        let call = match v {
            Value::Number(n, span) => {
                // A bare number is `velocity(n)`: on a rotation axis it has the same bounds.
                let def = table::law("velocity").expect("`velocity` is in the table");
                let params = if rotation { def.rotation } else { def.params };
                let call = Call {
                    name: Name {
                        text: def.name.to_string(),
                        span: *span,
                    },
                    args: vec![taskgram_language::ast::Arg {
                        key: None,
                        value: Value::Number(*n, *span),
                        span: *span,
                    }],
                    span: *span,
                };
                let what = format!("the `{axis}` law");
                let mut a = Binder::new(&call, &what, params, &mut self.diags);
                let v = a.number("v", &mut self.diags);
                a.finish(&mut self.diags);
                return Some(AxisLaw::Velocity(v));
            }
            Value::Call(c) => c.clone(),
            Value::Name(n) if table::law(&n.text).is_some_and(|d| d.bare) => bare_call(n),
            other => {
                let s = other.span();
                self.err("E0303", s, format!("`{axis}` needs a law: {}", law_list()));
                return None;
            }
        };
        let Some(def) = table::law(&call.name.text) else {
            let d = Diagnostic::error(
                "E0303",
                call.name.span,
                format!("unknown axis law `{}`; use {}", call.name.text, law_list()),
            );
            self.diags.push(did_you_mean(
                d,
                &call.name.text,
                table::LAWS.iter().map(|l| l.name),
            ));
            return None;
        };
        Some(self.law(&call, def, axis, rotation))
    }

    pub(super) fn law(
        &mut self,
        call: &Call,
        def: &'static LawDef,
        axis: &str,
        rotation: bool,
    ) -> AxisLaw {
        let what = format!("the `{axis}` law");
        let params = if rotation { def.rotation } else { def.params };
        let mut a = Binder::new(call, &what, params, &mut self.diags);
        let law = match def.id {
            LawId::Hold => AxisLaw::Hold,
            LawId::Free => AxisLaw::Free,
            LawId::Velocity => AxisLaw::Velocity(a.number("v", &mut self.diags)),
            LawId::Position | LawId::Offset => AxisLaw::Position {
                target: a.number("target", &mut self.diags),
                relative: def.id == LawId::Offset,
                gain: a.number("gain", &mut self.diags),
                max_speed: a.number("max_speed", &mut self.diags),
            },
            LawId::Force => AxisLaw::Force {
                set: a.number("set", &mut self.diags),
                q: a.number("q", &mut self.diags),
                k: a.number("k", &mut self.diags),
                offset: a.number("offset", &mut self.diags),
                max_speed: a.number("max_speed", &mut self.diags),
            },
            // `f − set = K·Δr − B·v` is `v = (1/B)(K·Δr − (f − set))`.
            LawId::Impedance => {
                let k = a.number("stiffness", &mut self.diags);
                let damping = a.number("damping", &mut self.diags);
                AxisLaw::Force {
                    set: a.number("set", &mut self.diags),
                    q: 1.0 / damping,
                    k,
                    offset: a.number("offset", &mut self.diags),
                    max_speed: a.number("max_speed", &mut self.diags),
                }
            }
        };
        a.finish(&mut self.diags);
        law
    }
}

/// "force(...), velocity(...), position(...), offset(...) or hold", for messages.
fn law_list() -> String {
    let laws: Vec<String> = table::LAWS
        .iter()
        .map(|l| {
            if l.bare {
                l.name.to_string()
            } else {
                format!("{}(...)", l.name)
            }
        })
        .collect();
    or_list(&laws)
}

/// A `position` law in a frame whose origin is the tool (`tool`, `start`) has no coordinate
/// but the distance from the start: it is measured from the start, as `offset` is.
/// Whether a value is the law `free` (bare or called).
fn is_free(v: &Value) -> bool {
    match v {
        Value::Name(n) => n.text == "free",
        Value::Call(c) => c.name.text == "free",
        _ => false,
    }
}

fn measured_in(law: AxisLaw, frame: &TaskFrame) -> AxisLaw {
    match (law, frame) {
        (
            AxisLaw::Position {
                target,
                gain,
                max_speed,
                ..
            },
            TaskFrame::Tool | TaskFrame::Start,
        ) => AxisLaw::Position {
            target,
            relative: true,
            gain,
            max_speed,
        },
        (law, _) => law,
    }
}
