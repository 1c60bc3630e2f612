//! `hexabot drive --gamepad [ID]`: a gamepad through the `gilrs` crate (the `gamepad`
//! feature). This module only opens the pad and turns gilrs's events into
//! [`hexabot_hw::drive::PadEvent`]s; the mapping to the live command, the stop latch and
//! the disconnect's stop-and-hold are [`hexabot_hw::drive::gamepad`]'s, tested there.

use gilrs::{Axis, Button, EventType, GamepadId, Gilrs};
use hexabot_hw::drive::{PadAxis, PadButton, PadEvent, PadEvents};

/// The events of one pad; the others' are dropped.
pub struct GilrsPad {
    gilrs: Gilrs,
    id: GamepadId,
    /// The pad was connected when opened: the mapping learns it first.
    connected_at_open: bool,
}

/// The pad `wanted` (gilrs's id, as listed by [`describe`]), or the first connected one:
/// the pad and its name; the message says what is connected when it cannot.
pub fn open(wanted: Option<usize>) -> Result<(GilrsPad, String), String> {
    let gilrs = Gilrs::new().map_err(|e| format!("cannot read gamepads: {e}"))?;
    let found = gilrs
        .gamepads()
        .find(|(id, _)| wanted.is_none_or(|w| usize::from(*id) == w))
        .map(|(id, pad)| (id, pad.name().to_string()));
    let Some((id, name)) = found else {
        let what = match wanted {
            Some(w) => format!("no gamepad {w} connected"),
            None => "no gamepad connected".to_string(),
        };
        return Err(format!(
            "{what} ({}; on Linux the pad's /dev/input/event* must be readable by this user)",
            describe(&gilrs)
        ));
    };
    Ok((
        GilrsPad {
            gilrs,
            id,
            connected_at_open: true,
        },
        format!("{} {name}", usize::from(id)),
    ))
}

/// The connected pads, `ID NAME` each, or `none found`.
fn describe(gilrs: &Gilrs) -> String {
    let pads: Vec<String> = gilrs
        .gamepads()
        .map(|(id, pad)| format!("{} {}", usize::from(id), pad.name()))
        .collect();
    if pads.is_empty() {
        "none found".into()
    } else {
        format!("connected: {}", pads.join(", "))
    }
}

impl PadEvents for GilrsPad {
    fn next_event(&mut self) -> Option<PadEvent> {
        if std::mem::take(&mut self.connected_at_open) {
            return Some(PadEvent::Connected);
        }
        while let Some(event) = self.gilrs.next_event() {
            if event.id != self.id {
                continue;
            }
            if let Some(e) = translate(event.event) {
                return Some(e);
            }
        }
        None
    }
}

/// gilrs's event as the mapping's, or `None` for one it does not use (repeats, analog
/// button values, other axes and buttons).
fn translate(event: EventType) -> Option<PadEvent> {
    Some(match event {
        EventType::Connected => PadEvent::Connected,
        EventType::Disconnected => PadEvent::Disconnected,
        EventType::AxisChanged(a, value, _) => PadEvent::Axis(axis(a)?, f64::from(value)),
        EventType::ButtonPressed(b, _) => PadEvent::Pressed(button(b)?),
        EventType::ButtonReleased(b, _) => PadEvent::Released(button(b)?),
        _ => return None,
    })
}

fn axis(a: Axis) -> Option<PadAxis> {
    Some(match a {
        Axis::LeftStickX => PadAxis::LeftX,
        Axis::LeftStickY => PadAxis::LeftY, // gilrs: up is positive on every system
        Axis::RightStickX => PadAxis::RightX,
        _ => return None,
    })
}

fn button(b: Button) -> Option<PadButton> {
    Some(match b {
        Button::South => PadButton::South,
        Button::East => PadButton::East,
        Button::West => PadButton::West,
        Button::North => PadButton::North,
        Button::LeftTrigger => PadButton::LeftBumper, // gilrs's names: LB is LeftTrigger
        Button::RightTrigger => PadButton::RightBumper,
        Button::DPadUp => PadButton::DPadUp,
        Button::DPadDown => PadButton::DPadDown,
        Button::DPadLeft => PadButton::DPadLeft,
        Button::DPadRight => PadButton::DPadRight,
        Button::Start => PadButton::Start,
        Button::Select => PadButton::Select,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// gilrs's names to the standard layout's, as the table of docs/guide/servos.md.
    #[test]
    fn gilrs_names_become_the_mappings() {
        assert_eq!(axis(Axis::LeftStickX), Some(PadAxis::LeftX));
        assert_eq!(axis(Axis::LeftStickY), Some(PadAxis::LeftY));
        assert_eq!(axis(Axis::RightStickX), Some(PadAxis::RightX));
        assert_eq!(axis(Axis::RightStickY), None);
        let table = [
            (Button::South, PadButton::South),
            (Button::East, PadButton::East),
            (Button::West, PadButton::West),
            (Button::North, PadButton::North),
            (Button::LeftTrigger, PadButton::LeftBumper),
            (Button::RightTrigger, PadButton::RightBumper),
            (Button::DPadUp, PadButton::DPadUp),
            (Button::DPadDown, PadButton::DPadDown),
            (Button::DPadLeft, PadButton::DPadLeft),
            (Button::DPadRight, PadButton::DPadRight),
            (Button::Start, PadButton::Start),
            (Button::Select, PadButton::Select),
        ];
        for (g, b) in table {
            assert_eq!(button(g), Some(b), "{g:?}");
        }
        assert_eq!(table.len(), PadButton::ALL.len(), "every button of the mapping");
        for g in [Button::LeftTrigger2, Button::RightTrigger2, Button::Mode, Button::C] {
            assert_eq!(button(g), None, "{g:?} is not used");
        }
    }
}
