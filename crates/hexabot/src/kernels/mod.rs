//! Speed code: lane arithmetic (several angles or configurations side by side) and the
//! choice of instruction set at run time ([`dispatch`]). Nothing else in the crate names
//! an instruction set, writes `unsafe` or a fused multiply-add; the rest of the crate
//! calls the plain names exported here, and every public function returns the same bits
//! on every path.

pub mod dispatch;
pub mod trig;
