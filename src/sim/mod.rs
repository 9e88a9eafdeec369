//! The autonomous-feasibility teacher: weather, a physically motivated failure model over the
//! terrain's hidden attributes, and seeded traversals.

pub mod dataset;
pub mod teacher;
pub mod weather;

pub use teacher::{EdgeConditions, FailureModel, Outcome, Teacher};
pub use weather::{Weather, WeatherClass};
