//! What the C-ABI tests of an FMU built on fmi-layer share: an importer's side of the FMI 2.0
//! C ABI ([`fmi2`]), which calls the FMU through a table of its exported functions
//! ([`fmi2::Fmi2Functions`], filled from the linked exports by [`fmi2_exports!`], the same
//! kind of table a dlopen importer fills), an FMI 3.0 importer of the layer's functions
//! ([`fmi3`]), per-thread allocation accounting ([`alloc`]) and runs of scenarios through
//! either C ABI to compare threaded with sequential runs ([`threads`]).
//!
//! A test crate names its FMU once:
//! ```ignore
//! fmi_test_support::fmi2_exports!(BrakeGroan: brakegroan::fmi2,
//!     guid = brakegroan::model_description::GUID,
//!     inputs = &brakegroan::model_description::group::INPUTS);
//! pub type Fmu = fmi_test_support::fmi2::Fmu<BrakeGroan>;
//! ```

#![allow(clippy::missing_safety_doc)]

pub mod alloc;
pub mod fmi2;
pub mod fmi3;
pub mod random;
pub mod threads;
