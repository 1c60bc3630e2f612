//! `view --robot --live`: the library's live gait engine ([`hexabot::hexapod::live`]) run
//! on its own thread at [`LIVE_TICK`], its poses streamed to the page and its command set
//! by the page.
//!
//! Routes (the live view's, beside the robot view's): `GET /api/live` (the limits and the
//! tick), `GET /api/live/stream` (server-sent events: one JSON frame per tick, the latest
//! one to a reader that fell behind), `POST /api/live/command?…` and `POST
//! /api/live/stop` (both need the `X-Hexabot: live` header, which a page of another origin
//! cannot send). Command parameters carry their units in their names: `forward_mm_s`,
//! `lateral_mm_s`, `yaw_deg_s`, `height_mm`, `roll_deg`, `pitch_deg` (missing: 0) and
//! `gait` (`tripod`, `ripple`, `wave`, `tetrapod`; missing: the current one). The frame's
//! schema is in `docs/formats/live-stream.md`.

use super::feed::{Feed, Subscription};
use super::robot::state_json;
use crate::failure::Failure;
use crate::robot_file::LoadedRobot;
use anyhow::Result;
use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::GaitKind;
use hexabot::hexapod::live::{LiveCommand, LiveEngine, LiveLimits, LiveTick};
use serde_json::{json, Value};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The engine's time step, s: 100 ticks and frames a second, twice the 50 the page needs.
pub const LIVE_TICK: f64 = 0.01;
/// A loop that fell this far behind its schedule (a busy machine) restarts it from now
/// instead of running ticks back to back to catch up.
const MAX_LAG: Duration = Duration::from_millis(100);

/// The engine, shared by its thread and the command routes.
pub struct Live {
    robot: Arc<LoadedRobot>,
    engine: Mutex<LiveEngine<'static>>,
    feed: Arc<Feed>,
}

impl Live {
    /// Start the engine's thread for `robot` (the model is kept for the process's life).
    pub fn start(robot: Arc<LoadedRobot>) -> Result<Arc<Live>> {
        let model: &'static hexabot::HexapodModel = Box::leak(Box::new(robot.model.clone()));
        let engine = LiveEngine::new(model, LiveLimits::default())
            .map_err(|e| Failure::bad_input(format!("--live: the live limits do not fit this robot: {e}")))?;
        let live = Arc::new(Live {
            robot,
            engine: Mutex::new(engine),
            feed: Feed::new(),
        });
        let runner = live.clone();
        std::thread::Builder::new()
            .name("hexabot-view-live".into())
            .spawn(move || runner.run())?;
        Ok(live)
    }

    /// Tick forever on a fixed schedule and publish every tick's frame.
    fn run(&self) {
        let period = Duration::from_secs_f64(LIVE_TICK);
        let mut next = Instant::now();
        let mut seq: u64 = 0;
        loop {
            let tick = {
                let mut engine = self.engine.lock().unwrap_or_else(|e| e.into_inner());
                engine.tick(LIVE_TICK)
            };
            if let Ok(tick) = tick {
                seq += 1;
                if let Ok(frame) = frame_json(&self.robot, seq, &tick) {
                    self.feed.publish(frame.to_string());
                }
            }
            next += period;
            let now = Instant::now();
            if now > next + MAX_LAG {
                next = now;
            }
            std::thread::sleep(next.saturating_duration_since(now));
        }
    }

    /// A reader of the frames, or `None` at the cap.
    pub fn subscribe(&self) -> Option<Subscription> {
        self.feed.subscribe()
    }

    /// `/api/live`: the limits (in the command's units) and the tick.
    pub fn info_json(&self) -> Value {
        let engine = self.engine.lock().unwrap_or_else(|e| e.into_inner());
        let l = engine.limits();
        json!({
            "tick_s": LIVE_TICK,
            "limits": {
                "max_speed_mm_s": l.max_speed * 1e3,
                "max_yaw_deg_s": l.max_yaw_rate.to_degrees(),
                "max_height_mm": l.max_height * 1e3,
                "max_tilt_deg": l.max_tilt.to_degrees(),
                "accel_mm_s2": l.accel * 1e3,
                "yaw_accel_deg_s2": l.yaw_accel.to_degrees(),
                "height_rate_mm_s": l.height_rate * 1e3,
                "tilt_rate_deg_s": l.tilt_rate.to_degrees(),
                "min_margin_mm": l.min_margin * 1e3,
            },
            "gaits": GaitKind::ALL.map(GaitKind::as_str),
        })
    }

    /// Set the command from the query (module documentation); the command as taken.
    pub fn command(&self, params: &[Option<String>]) -> Result<Value> {
        let mut engine = self.engine.lock().unwrap_or_else(|e| e.into_inner());
        let now = *engine.command();
        let mut v = [0.0; 6];
        for (i, name) in NUMBERS.iter().enumerate() {
            if let Some(text) = &params[i] {
                v[i] = match text.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ => crate::bad_input!("{name} = '{text}': expected a finite number"),
                };
            }
        }
        let gait = match &params[6] {
            None => now.gait,
            Some(g) => match GaitKind::ALL.into_iter().find(|k| k.as_str() == g) {
                Some(k) => k,
                None => crate::bad_input!("gait = '{g}': expected one of tripod, ripple, wave, tetrapod"),
            },
        };
        let command = LiveCommand {
            velocity: BodyCommand {
                forward: v[0] * 1e-3,
                lateral: v[1] * 1e-3,
                yaw_rate: v[2].to_radians(),
            },
            height: v[3] * 1e-3,
            roll: v[4].to_radians(),
            pitch: v[5].to_radians(),
            gait,
        };
        engine.set_command(command).map_err(|e| {
            Failure::bad_input(format!(
                "command (forward_mm_s {}, lateral_mm_s {}, yaw_deg_s {}, height_mm {}, roll_deg {}, pitch_deg {}) refused: {e}",
                v[0], v[1], v[2], v[3], v[4], v[5]
            ))
        })?;
        Ok(json!({"command": command_json(&command)}))
    }

    /// Stop: the velocity ramps to zero.
    pub fn stop(&self) -> Value {
        let mut engine = self.engine.lock().unwrap_or_else(|e| e.into_inner());
        engine.stop();
        json!({"command": command_json(engine.command())})
    }
}

/// The numeric parameters of `/api/live/command`, in order (then `gait`).
pub const NUMBERS: [&str; 6] = [
    "forward_mm_s",
    "lateral_mm_s",
    "yaw_deg_s",
    "height_mm",
    "roll_deg",
    "pitch_deg",
];
/// Every parameter of `/api/live/command`.
pub const PARAMETERS: [&str; 7] = [
    "forward_mm_s",
    "lateral_mm_s",
    "yaw_deg_s",
    "height_mm",
    "roll_deg",
    "pitch_deg",
    "gait",
];

/// A command in the command's units.
fn command_json(c: &LiveCommand) -> Value {
    json!({
        "forward_mm_s": c.velocity.forward * 1e3,
        "lateral_mm_s": c.velocity.lateral * 1e3,
        "yaw_deg_s": c.velocity.yaw_rate.to_degrees(),
        "height_mm": c.height * 1e3,
        "roll_deg": c.roll.to_degrees(),
        "pitch_deg": c.pitch.to_degrees(),
        "gait": c.gait.as_str(),
    })
}

/// One frame of the stream (`docs/formats/live-stream.md`): the tick's number and time,
/// the command, the ramped state, the outcome and its reason, and the robot's state as
/// `/api/robot/fk` gives it.
fn frame_json(robot: &LoadedRobot, seq: u64, d: &LiveTick) -> Result<Value> {
    let s = &d.state;
    let refusal = d.outcome.refusal();
    // The drawing's support is the engine's: its stance flags, polygon and margin (not
    // the feet within 1 mm of the ground, which would count a foot starting its swing).
    let lu = robot.length_unit;
    let mut state = state_json(robot, &s.robot)?;
    for (k, on) in d.contact.0.iter().enumerate() {
        state["legs"][k]["on_ground"] = Value::Bool(*on);
    }
    state["support"] = json!(d
        .support
        .vertices()
        .iter()
        .map(|p| [lu.si_to_unit(p.x), lu.si_to_unit(p.y)])
        .collect::<Vec<_>>());
    state["com"] = json!([lu.si_to_unit(d.com_xy.x), lu.si_to_unit(d.com_xy.y)]);
    state["margin"] = json!(lu.si_to_unit(d.margin));
    state["margin_support"] = json!("the engine's stance feet");
    Ok(json!({
        "seq": seq,
        "t_s": s.t,
        "command": command_json(&d.command),
        "ramped": command_json(&s.ramped),
        "gait": s.gait.as_str(),
        "pending_gait": d.pending_gait.map(GaitKind::as_str),
        "outcome": d.outcome.as_str(),
        "refusal": refusal.map(|r| json!({"kind": r.as_str(), "message": r.to_string()})),
        "cycle_time_s": d.cycle_time,
        "margin_mm": d.margin * 1e3,
        "contact": d.contact.0,
        "body_xy_mm": [s.planar.x * 1e3, s.planar.y * 1e3],
        "body_yaw_deg": s.planar.yaw.to_degrees(),
        "state": state,
    }))
}
