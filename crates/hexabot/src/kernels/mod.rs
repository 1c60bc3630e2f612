//! Speed code: lane arithmetic (several angles or configurations side by side) and the
//! choice of instruction set at run time. The rest of the crate calls the plain names
//! exported here.

pub mod trig;
