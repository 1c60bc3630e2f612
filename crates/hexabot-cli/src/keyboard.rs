//! `hexabot drive --keyboard`: the terminal's keys as the live command
//! ([`hexabot_hw::drive::CommandInput`]), with the live view's keys, and the terminal's
//! raw mode, restored on every way out (a guard's drop, and a panic hook).
//!
//! A terminal reports no key releases, only presses and the repeats of the key held (after
//! the terminal's repeat delay). So a walking key (W/S/A/D/Q/E) sets the velocity, each
//! repeat refreshes it, and the drive's watchdog sets it to zero once the repeats stop;
//! any other key sets the velocity to zero (a new key ends the repeats of the old one).
//!
//! A terminal that closes (its reads fail) is a hang-up: one stop request, the same one
//! a SIGHUP for it makes.

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use hexabot::hexapod::body_trajectory::BodyCommand;
use hexabot::hexapod::gait::GaitKind;
use hexabot::hexapod::live::{LiveCommand, LiveLimits};
use hexabot_hw::drive::CommandInput;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Body height step of R/F, m (the live view's 2 mm).
pub const HEIGHT_STEP: f64 = 0.002;
/// Tilt step of an arrow key, rad (the live view's 1°).
pub const TILT_STEP: f64 = std::f64::consts::PI / 180.0;

/// What a key does to the command; `None` for a key that is not one of the drive's.
/// Walking keys command the full speed or yaw rate of `limits`; Esc and Ctrl-C are
/// stop requests, handled by the caller.
pub fn apply_key(key: &KeyEvent, command: &LiveCommand, limits: &LiveLimits) -> Option<LiveCommand> {
    let mut c = *command;
    let walk = |forward: f64, lateral: f64, yaw_rate: f64| BodyCommand {
        forward: forward * limits.max_speed,
        lateral: lateral * limits.max_speed,
        yaw_rate: yaw_rate * limits.max_yaw_rate,
    };
    c.velocity = BodyCommand::default();
    match key.code {
        KeyCode::Char(ch) => match ch.to_ascii_lowercase() {
            'w' => c.velocity = walk(1.0, 0.0, 0.0),
            's' => c.velocity = walk(-1.0, 0.0, 0.0),
            'a' => c.velocity = walk(0.0, 1.0, 0.0),
            'd' => c.velocity = walk(0.0, -1.0, 0.0),
            'q' => c.velocity = walk(0.0, 0.0, 1.0),
            'e' => c.velocity = walk(0.0, 0.0, -1.0),
            'r' => c.height = (c.height + HEIGHT_STEP).min(limits.max_height),
            'f' => c.height = (c.height - HEIGHT_STEP).max(-limits.max_height),
            '1' => c.gait = GaitKind::Tripod,
            '2' => c.gait = GaitKind::Ripple,
            '3' => c.gait = GaitKind::Wave,
            '4' => c.gait = GaitKind::Tetrapod,
            ' ' => {}
            _ => return None,
        },
        // ↑ pitches the nose down (positive pitch), ← rolls to the left (negative roll)
        KeyCode::Up => c.pitch = (c.pitch + TILT_STEP).min(limits.max_tilt),
        KeyCode::Down => c.pitch = (c.pitch - TILT_STEP).max(-limits.max_tilt),
        KeyCode::Left => c.roll = (c.roll - TILT_STEP).max(-limits.max_tilt),
        KeyCode::Right => c.roll = (c.roll + TILT_STEP).min(limits.max_tilt),
        _ => return None,
    }
    Some(c)
}

/// Is the key a stop request (Esc, Ctrl-C: in raw mode Ctrl-C is a key, not a signal)?
pub fn is_stop(key: &KeyEvent) -> bool {
    key.code == KeyCode::Esc || (key.code == KeyCode::Char('c') && key.modifiers.contains(KeyModifiers::CONTROL))
}

/// The terminal in raw mode while it lives.
pub struct RawMode(());

impl RawMode {
    /// Enter raw mode; a panic from here on restores the terminal before its message.
    pub fn enter() -> std::io::Result<RawMode> {
        crossterm::terminal::enable_raw_mode()?;
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let _ = crossterm::terminal::disable_raw_mode();
            previous(info);
        }));
        Ok(RawMode(()))
    }
}

impl Drop for RawMode {
    fn drop(&mut self) {
        let _ = crossterm::terminal::disable_raw_mode();
    }
}

/// The terminal's keys as the live command; stop keys add to `stops`, a closed terminal
/// sets `hangup`.
pub struct Keyboard {
    command: LiveCommand,
    limits: LiveLimits,
    stops: &'static AtomicU32,
    hangup: &'static AtomicBool,
}

impl Keyboard {
    /// Standing still, the command within `limits`.
    pub fn new(limits: LiveLimits, stops: &'static AtomicU32, hangup: &'static AtomicBool) -> Keyboard {
        Keyboard {
            command: LiveCommand::default(),
            limits,
            stops,
            hangup,
        }
    }
}

impl CommandInput for Keyboard {
    fn poll(&mut self, _t: f64) -> Option<LiveCommand> {
        let mut fresh = None;
        if hung_up() {
            self.hangup.store(true, Ordering::SeqCst);
            return None;
        }
        loop {
            match event::poll(std::time::Duration::ZERO) {
                Ok(true) => {}
                Ok(false) => break,
                Err(_) => {
                    self.hangup.store(true, Ordering::SeqCst); // the terminal is gone
                    break;
                }
            }
            let key = match event::read() {
                Ok(Event::Key(key)) => key,
                Ok(_) => continue,
                Err(_) => {
                    self.hangup.store(true, Ordering::SeqCst);
                    break;
                }
            };
            if key.kind == KeyEventKind::Release {
                continue;
            }
            if is_stop(&key) {
                self.stops.fetch_add(1, Ordering::SeqCst);
            } else if let Some(c) = apply_key(&key, &self.command, &self.limits) {
                self.command = c;
                fresh = Some(c);
            }
        }
        fresh
    }
}

/// Has the terminal on stdin hung up (its other end closed)? A read then gives end of
/// file, which the key reader does not report, so the terminal is asked directly.
#[cfg(unix)]
fn hung_up() -> bool {
    let mut fd = libc::pollfd {
        fd: libc::STDIN_FILENO,
        events: 0,
        revents: 0,
    };
    // SAFETY: one valid pollfd, no wait.
    let n = unsafe { libc::poll(&mut fd, 1, 0) };
    n > 0 && fd.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0
}

#[cfg(not(unix))]
fn hung_up() -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode) -> KeyEvent {
        KeyEvent::new(code, KeyModifiers::NONE)
    }

    /// The expected commands are the key table's (docs/guide/servos.md), written out.
    #[test]
    fn keys_set_the_commands_of_the_key_table() {
        let limits = LiveLimits::default();
        let stand = LiveCommand::default();
        let w = apply_key(&key(KeyCode::Char('w')), &stand, &limits).unwrap();
        assert_eq!(w.velocity.forward, limits.max_speed);
        assert_eq!((w.velocity.lateral, w.velocity.yaw_rate), (0.0, 0.0));
        let d = apply_key(&key(KeyCode::Char('D')), &w, &limits).unwrap();
        assert_eq!((d.velocity.forward, d.velocity.lateral), (0.0, -limits.max_speed));
        let e = apply_key(&key(KeyCode::Char('e')), &stand, &limits).unwrap();
        assert_eq!(e.velocity.yaw_rate, -limits.max_yaw_rate);
        // a pose key ends the walk (its repeats have stopped) and steps the pose
        let r = apply_key(&key(KeyCode::Char('r')), &w, &limits).unwrap();
        assert_eq!(r.velocity, BodyCommand::default());
        assert_eq!(r.height, HEIGHT_STEP);
        let up = apply_key(&key(KeyCode::Up), &stand, &limits).unwrap();
        assert_eq!(up.pitch, TILT_STEP);
        let left = apply_key(&key(KeyCode::Left), &stand, &limits).unwrap();
        assert_eq!(left.roll, -TILT_STEP);
        assert_eq!(
            apply_key(&key(KeyCode::Char('3')), &stand, &limits).unwrap().gait,
            GaitKind::Wave
        );
        assert_eq!(
            apply_key(&key(KeyCode::Char(' ')), &w, &limits).unwrap().velocity,
            BodyCommand::default()
        );
        assert_eq!(apply_key(&key(KeyCode::Char('x')), &w, &limits), None);
        // steps stop at the limits
        let mut c = stand;
        for _ in 0..100 {
            c = apply_key(&key(KeyCode::Char('f')), &c, &limits).unwrap();
            c = apply_key(&key(KeyCode::Right), &c, &limits).unwrap();
        }
        assert_eq!((c.height, c.roll), (-limits.max_height, limits.max_tilt));
        assert!(is_stop(&key(KeyCode::Esc)));
        assert!(is_stop(&KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)));
        assert!(!is_stop(&key(KeyCode::Char('c'))));
    }
}
