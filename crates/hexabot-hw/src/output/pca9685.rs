//! Two PCA9685 16-channel PWM boards on one I2C bus (18 servos need two), through the
//! `embedded-hal` 1.0 I2C trait (Linux's `/dev/i2c-N` by `linux-embedded-hal`; a mock bus
//! in the tests).
//!
//! **Frequency.** The board divides its oscillator (25 MHz inside, or an external clock)
//! by 4096 ticks per period and by `PRESCALE + 1`: `prescale = round(osc / (4096·f)) − 1`
//! (datasheet, section 7.3.5), 121 for 50 Hz on 25 MHz. The period actually produced is
//! `4096·(prescale + 1) / osc`, and a pulse of `p` µs is `round(p · osc / (prescale + 1)
//! / 10⁶)` ticks of it (4.88 µs each at 121).
//!
//! **Start.** Per board: MODE1 = SLEEP | AI (the prescaler is written only while the
//! oscillator sleeps), PRESCALE, MODE1 = AI (wake), 500 µs for the oscillator, then
//! MODE1 = RESTART | AI. AI (auto-increment) lets one write fill consecutive registers.
//!
//! **Frame.** One I2C write per board: the register address of the first used channel's
//! LED_ON_L, then ON_L, ON_H, OFF_L, OFF_H of each channel up to the last used one (ON = 0,
//! OFF = the pulse's ticks; a channel in between that drives no joint is held fully off).
//!
//! **Release.** ALL_LED_OFF_H = full off on each board: no pulses, the servos go limp.

use super::{Frame, ServoOutput};
use crate::calibration::{Calibration, Joint, BOARDS, CHANNELS_PER_BOARD};
use embedded_hal::delay::DelayNs;
use embedded_hal::i2c::I2c;
use hexabot::LegId;
use thiserror::Error;

/// MODE1 register.
pub const MODE1: u8 = 0x00;
/// LED0_ON_L: the first channel's first register; channel n's is `LED0_ON_L + 4n`.
pub const LED0_ON_L: u8 = 0x06;
/// ALL_LED_OFF_H: the full-off bit (4) of every channel at once.
pub const ALL_LED_OFF_H: u8 = 0xFD;
/// PRESCALE register.
pub const PRESCALE: u8 = 0xFE;
/// MODE1 bit: restart the PWM channels after a sleep.
pub const MODE1_RESTART: u8 = 0x80;
/// MODE1 bit: register auto-increment.
pub const MODE1_AI: u8 = 0x20;
/// MODE1 bit: oscillator off (low power).
pub const MODE1_SLEEP: u8 = 0x10;
/// The full-on / full-off bit in an ON_H or OFF_H register.
pub const FULL_BIT: u8 = 0x10;
/// The board's internal oscillator, Hz.
pub const INTERNAL_OSCILLATOR_HZ: f64 = 25e6;
/// The default I2C addresses of the two boards (A0 open, A0 bridged).
pub const DEFAULT_ADDRESSES: [u8; 2] = [0x40, 0x41];
/// Ticks of one PWM period.
pub const TICKS: f64 = 4096.0;

/// Why PCA9685 settings are not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Pca9685Error {
    /// The prescale for the frequency asked is outside the register's range 3..=255.
    #[error("{frequency_hz} Hz on a {oscillator_hz} Hz oscillator needs prescale {prescale}, outside the board's 3..=255 (about 24–1526 Hz on 25 MHz)")]
    Prescale {
        /// Hz.
        frequency_hz: f64,
        /// Hz.
        oscillator_hz: f64,
        /// round(osc / (4096·f)) − 1 (before the range check).
        prescale: f64,
    },
    /// An I2C address outside 7 bits or two boards at one address.
    #[error("I2C addresses {0:#04x} and {1:#04x}: each board needs its own 7-bit address")]
    Addresses(u8, u8),
}

/// The PRESCALE value for `frequency_hz` on `oscillator_hz`: round(osc / (4096·f)) − 1.
///
/// ```
/// assert_eq!(hexabot_hw::output::pca9685::prescale(25e6, 50.0).unwrap(), 121);
/// ```
pub fn prescale(oscillator_hz: f64, frequency_hz: f64) -> Result<u8, Pca9685Error> {
    let p = (oscillator_hz / (TICKS * frequency_hz)).round() - 1.0;
    if (3.0..=255.0).contains(&p) {
        Ok(p as u8)
    } else {
        Err(Pca9685Error::Prescale {
            frequency_hz,
            oscillator_hz,
            prescale: if p.is_finite() { p } else { f64::MAX },
        })
    }
}

/// Settings of the two boards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pca9685Settings {
    /// I2C addresses of board 0 and board 1.
    pub addresses: [u8; 2],
    /// The oscillator, Hz.
    pub oscillator_hz: f64,
    /// The servo frame rate, Hz.
    pub frequency_hz: f64,
}

impl Default for Pca9685Settings {
    /// 0x40 and 0x41, the internal 25 MHz oscillator, 50 Hz.
    fn default() -> Self {
        Pca9685Settings {
            addresses: DEFAULT_ADDRESSES,
            oscillator_hz: INTERNAL_OSCILLATOR_HZ,
            frequency_hz: 50.0,
        }
    }
}

/// The two boards on a bus.
pub struct Pca9685Pair<B: I2c> {
    bus: B,
    addresses: [u8; 2],
    /// One tick, µs: (prescale + 1) / osc.
    tick_us: f64,
    /// Board and channel of every joint, `LegId` order.
    outputs: [[(u8, u8); 3]; 6],
    /// The span of used channels on each board (first, last), if any.
    spans: [Option<(u8, u8)>; 2],
}

/// One board's burst: the first register address and 4 bytes per channel.
const BURST: usize = 1 + 4 * CHANNELS_PER_BOARD as usize;

impl<B: I2c> Pca9685Pair<B> {
    /// Check the settings, then start both boards (module documentation): MODE1, PRESCALE,
    /// MODE1, a 500 µs wait on `delay`, MODE1 with RESTART. A board that drives no joint
    /// is left alone.
    pub fn start(
        mut bus: B,
        delay: &mut impl DelayNs,
        calibration: &Calibration,
        settings: &Pca9685Settings,
    ) -> Result<Self, StartError<B::Error>> {
        let [a0, a1] = settings.addresses;
        if a0 == a1 || a0 > 0x7F || a1 > 0x7F {
            return Err(StartError::Settings(Pca9685Error::Addresses(a0, a1)));
        }
        let p = prescale(settings.oscillator_hz, settings.frequency_hz).map_err(StartError::Settings)?;
        let outputs = LegId::ALL.map(|leg| {
            Joint::ALL
                .map(|j| calibration.servo(leg, j).output)
                .map(|c| (c.board, c.channel))
        });
        let mut spans: [Option<(u8, u8)>; BOARDS as usize] = [None; BOARDS as usize];
        for &(board, channel) in outputs.iter().flatten() {
            let span = &mut spans[board as usize];
            *span = Some(match *span {
                None => (channel, channel),
                Some((lo, hi)) => (lo.min(channel), hi.max(channel)),
            });
        }
        for (board, span) in spans.iter().enumerate() {
            if span.is_none() {
                continue;
            }
            let a = settings.addresses[board];
            bus.write(a, &[MODE1, MODE1_SLEEP | MODE1_AI])
                .map_err(StartError::Bus)?;
            bus.write(a, &[PRESCALE, p]).map_err(StartError::Bus)?;
            bus.write(a, &[MODE1, MODE1_AI]).map_err(StartError::Bus)?;
        }
        delay.delay_us(500); // the oscillator's start-up time (datasheet 7.3.1.1)
        for (board, span) in spans.iter().enumerate() {
            if span.is_some() {
                let a = settings.addresses[board];
                bus.write(a, &[MODE1, MODE1_RESTART | MODE1_AI])
                    .map_err(StartError::Bus)?;
            }
        }
        Ok(Pca9685Pair {
            bus,
            addresses: settings.addresses,
            tick_us: (f64::from(p) + 1.0) / settings.oscillator_hz * 1e6,
            outputs,
            spans,
        })
    }

    /// The ticks of a pulse of `pulse_us` µs, round(p / tick), at most 4095.
    pub fn ticks(&self, pulse_us: u16) -> u16 {
        (f64::from(pulse_us) / self.tick_us).round().min(TICKS - 1.0) as u16
    }

    /// The length of one tick, µs.
    pub fn tick_us(&self) -> f64 {
        self.tick_us
    }

    /// The bus (the tests check what was sent).
    pub fn into_inner(self) -> B {
        self.bus
    }
}

/// Why the boards did not start.
#[derive(Debug, Error)]
pub enum StartError<E: std::fmt::Debug> {
    /// The settings.
    #[error("{0}")]
    Settings(Pca9685Error),
    /// The bus refused a write.
    #[error("I2C write failed: {0:?}")]
    Bus(E),
}

impl<B: I2c> ServoOutput for Pca9685Pair<B> {
    fn write_frame(&mut self, frame: &Frame) -> std::io::Result<()> {
        // OFF ticks of every channel of both boards; None: the channel drives no joint
        let mut off: [[Option<u16>; CHANNELS_PER_BOARD as usize]; BOARDS as usize] = Default::default();
        for leg in LegId::ALL {
            for j in Joint::ALL {
                let (board, channel) = self.outputs[leg.index()][j.index()];
                off[board as usize][channel as usize] = Some(self.ticks(frame.pulses.get(leg, j)));
            }
        }
        for (board, span) in self.spans.iter().enumerate() {
            let Some((lo, hi)) = *span else { continue };
            let mut bytes = [0u8; BURST];
            bytes[0] = LED0_ON_L + 4 * lo;
            let mut n = 1;
            for ch in lo..=hi {
                let [off_l, off_h] = match off[board][ch as usize] {
                    Some(t) => t.to_le_bytes(),
                    None => [0, FULL_BIT],
                };
                bytes[n..n + 4].copy_from_slice(&[0, 0, off_l, off_h]); // ON = 0
                n += 4;
            }
            self.bus
                .write(self.addresses[board], &bytes[..n])
                .map_err(|e| std::io::Error::other(format!("I2C write to {:#04x}: {e:?}", self.addresses[board])))?;
        }
        Ok(())
    }

    fn release(&mut self) -> std::io::Result<()> {
        for (board, span) in self.spans.iter().enumerate() {
            if span.is_some() {
                self.bus
                    .write(self.addresses[board], &[ALL_LED_OFF_H, FULL_BIT])
                    .map_err(|e| {
                        std::io::Error::other(format!("I2C write to {:#04x}: {e:?}", self.addresses[board]))
                    })?;
            }
        }
        Ok(())
    }
}

/// Open `/dev/i2c-N` and start the boards on it.
#[cfg(target_os = "linux")]
pub fn open_linux(
    path: &str,
    calibration: &Calibration,
    settings: &Pca9685Settings,
) -> std::io::Result<Pca9685Pair<linux_embedded_hal::I2cdev>> {
    let bus = linux_embedded_hal::I2cdev::new(path).map_err(|e| std::io::Error::other(format!("{path}: {e}")))?;
    Pca9685Pair::start(bus, &mut linux_embedded_hal::Delay, calibration, settings)
        .map_err(|e| std::io::Error::other(format!("{path}: {e}")))
}
