//! One module per subcommand. No subcommand imports another: what two share lives outside
//! `cmd/` (option groups in `args.rs`, renderings in `report/`, file formats in `formats/`).

pub mod drive;
pub mod dynamics;
pub mod export;
pub mod fk;
pub mod ik;
pub mod jacobian;
pub mod leg;
pub mod plot;
pub mod robot;
pub mod servo;
pub mod simulate;
pub mod singularity;
pub mod view;
pub mod walk;
