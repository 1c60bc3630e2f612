//! The PCA9685 pair against a mock I2C bus (`embedded-hal-mock`): the exact register
//! writes of the start (MODE1, PRESCALE for 50 Hz, MODE1, RESTART), one auto-increment
//! burst per board per frame with LED_ON/OFF of every channel, and the release.

use embedded_hal::delay::DelayNs;
use embedded_hal_mock::eh1::i2c::{Mock, Transaction};
use hexabot::LegId;
use hexabot_hw::calibration::{nominal_servos, Calibration, Joint, Pulses};
use hexabot_hw::output::pca9685::{prescale, Pca9685Pair, Pca9685Settings};
use hexabot_hw::output::{Frame, ServoOutput};

/// A delay that records how long it was asked to wait.
#[derive(Default)]
struct Recorded(u64);

impl DelayNs for Recorded {
    fn delay_ns(&mut self, ns: u32) {
        self.0 += u64::from(ns);
    }
}

// The datasheet's PRESCALE for 50 Hz on the 25 MHz oscillator, by hand:
// 25e6 / (4096 · 50) = 122.0703…, rounded 122, minus 1.
const PRESCALE_50_HZ: u8 = 121;
// One tick then lasts (121 + 1) / 25e6 s = 4.88 µs.
const TICK_US: f64 = 122.0 / 25.0;

fn calibration() -> Calibration {
    let robot = hexabot::HexapodModel::default_robot();
    Calibration::new(&robot, &nominal_servos(&robot)).unwrap()
}

fn start_transactions() -> Vec<Transaction> {
    let mut t = Vec::new();
    for a in [0x40, 0x41] {
        t.push(Transaction::write(a, vec![0x00, 0x30])); // MODE1 = SLEEP | AI
        t.push(Transaction::write(a, vec![0xFE, PRESCALE_50_HZ]));
        t.push(Transaction::write(a, vec![0x00, 0x20])); // MODE1 = AI: wake
    }
    for a in [0x40, 0x41] {
        t.push(Transaction::write(a, vec![0x00, 0xA0])); // MODE1 = RESTART | AI
    }
    t
}

#[test]
fn prescale_for_50_hz_on_25_mhz_is_121() {
    assert_eq!(prescale(25e6, 50.0).unwrap(), PRESCALE_50_HZ);
    // an external 24.576 MHz clock: 24.576e6 / 204800 = 120.0 → 119
    assert_eq!(prescale(24.576e6, 50.0).unwrap(), 119);
    assert!(prescale(25e6, 10.0).is_err()); // 610 > 255
    assert!(prescale(25e6, 2000.0).is_err()); // 2 < 3
    assert!(prescale(25e6, 0.0).is_err());
    assert!(prescale(f64::NAN, 50.0).is_err());
}

#[test]
fn start_writes_mode1_prescale_and_restart_then_waits_for_the_oscillator() {
    let cal = calibration();
    let mut bus = Mock::new(&start_transactions());
    let mut delay = Recorded::default();
    let pair = Pca9685Pair::start(bus.clone(), &mut delay, &cal, &Pca9685Settings::default()).unwrap();
    assert!(delay.0 >= 500_000, "waited {} ns, the oscillator needs 500 µs", delay.0);
    assert!((pair.tick_us() - TICK_US).abs() < 1e-12);
    drop(pair);
    bus.done();
}

/// LED_ON_L … LED_OFF_H of one channel: on at tick 0, off after `ticks`.
fn channel_bytes(ticks: u16) -> [u8; 4] {
    [0, 0, (ticks & 0xFF) as u8, (ticks >> 8) as u8]
}

#[test]
fn a_frame_is_one_burst_per_board_with_on_and_off_ticks_per_channel() {
    let cal = calibration();
    // Pulses chosen per joint: 1000 + 10·(3·leg + joint) µs.
    let mut pulses = Pulses::default();
    for leg in LegId::ALL {
        for j in Joint::ALL {
            pulses.0[leg.index()][j.index()] = 1000 + 10 * (3 * leg.index() + j.index()) as u16;
        }
    }
    let ticks = |us: u16| (f64::from(us) / TICK_US).round() as u16;
    let mut expected = start_transactions();
    // Board 0 holds the left legs on channels 0-2, 4-6, 8-10 (the nominal map): one write
    // from LED0_ON_L (0x06) over channels 0..=10; channels 3 and 7 drive nothing: full off.
    for (board, legs) in [(0x40u8, [0usize, 1, 2]), (0x41, [3, 4, 5])] {
        let mut bytes = vec![0x06];
        for ch in 0..=10u8 {
            let (k, j) = ((ch / 4) as usize, (ch % 4) as usize);
            if j == 3 {
                bytes.extend([0, 0, 0, 0x10]);
            } else {
                bytes.extend(channel_bytes(ticks(pulses.0[legs[k]][j])));
            }
        }
        assert_eq!(bytes.len(), 1 + 4 * 11);
        expected.push(Transaction::write(board, bytes));
    }
    // release: ALL_LED_OFF_H = full off on each board
    expected.push(Transaction::write(0x40, vec![0xFD, 0x10]));
    expected.push(Transaction::write(0x41, vec![0xFD, 0x10]));
    let mut bus = Mock::new(&expected);
    let mut pair =
        Pca9685Pair::start(bus.clone(), &mut Recorded::default(), &cal, &Pca9685Settings::default()).unwrap();
    let q = hexabot::HexapodModel::default_robot().standing_state().q;
    pair.write_frame(&Frame { t: 0.0, q, pulses }).unwrap();
    pair.release().unwrap();
    drop(pair);
    bus.done();
}

/// A tick is 4.88 µs: the pulse a tick count stands for is within half a tick of the pulse.
const HALF_TICK_US: f64 = 0.5 * TICK_US;

#[test]
fn ticks_are_within_half_a_tick_of_every_pulse() {
    let cal = calibration();
    let mut bus = Mock::new(&start_transactions());
    let pair = Pca9685Pair::start(bus.clone(), &mut Recorded::default(), &cal, &Pca9685Settings::default()).unwrap();
    for us in 400..=2600u16 {
        let back = f64::from(pair.ticks(us)) * TICK_US;
        assert!((back - f64::from(us)).abs() <= HALF_TICK_US + 1e-9, "{us} µs → {back}");
    }
    // 1500 µs by hand: 1500 / 4.88 = 307.38 → 307 ticks (0x133)
    assert_eq!(pair.ticks(1500), 307);
    drop(pair);
    bus.done();
}

#[test]
fn two_boards_at_one_address_are_refused() {
    let cal = calibration();
    let settings = Pca9685Settings {
        addresses: [0x40, 0x40],
        ..Default::default()
    };
    let mut bus = Mock::new(&[]);
    assert!(Pca9685Pair::start(bus.clone(), &mut Recorded::default(), &cal, &settings).is_err());
    bus.done();
}
