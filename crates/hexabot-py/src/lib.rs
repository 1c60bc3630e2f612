//! The `hexabot._native` extension module: the hexabot library on numpy arrays, SI
//! units (m, rad, s, kg, N·m). Every call wraps one library function; inputs are
//! checked here for shape and dtype and by the library for count, finiteness and the
//! numeric domain; errors become `hexabot.errors` exceptions carrying the numbers.

mod array;
mod error;
mod formats;
mod leg;
mod robot;
mod simulate;
mod threads;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<leg::Leg>()?;
    m.add_class::<robot::Robot>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    Ok(())
}
