//! FMU states: the layer's envelope around a model's payload, and its explicit byte format.
//!
//! Layout (all little-endian), format version 2:
//! ```text
//! magic (the model's STATE_MAGIC)  4 bytes
//! format version u16               2
//! reserved u16 (0)                 2
//! payload length u32               4   (everything between this field and the CRC)
//! GUID                             u16 length + UTF-8
//! phase u8                         1   (bit number of the phase)
//! start time f64                   8
//! stop time flag u8 + f64          9
//! clock: base f64, step f64, steps u64, summed steps f64   32
//! settable Real count u16, then per settable Real in XML order:
//!     value reference u32, value f64, first time derivative f64 (0 for parameters)
//! model payload                    the rest (Model::write_payload)
//! CRC-32 (IEEE) u32                4   over everything before it
//! ```
//! Never a memory image: pointers and padding never leave the process.

use crate::model::Model;
use crate::payload::Reader;
use crate::phase::Phase;

/// 2: the clock holds the steps' floating-point sum (version 1 did not).
const VERSION: u16 = 2;
const HEADER: usize = 12;
const TRAILER: usize = 4;

/// An instance's state at one instant, as plain data: the layer's part and the model's payload.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuState<P> {
    pub phase: Phase,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The clock: base time, step, steps since the base, the steps added up from the start.
    pub clock: (f64, f64, u64, f64),
    /// Every settable Real: (value reference, value, first time derivative).
    pub reals: Vec<(u32, f64, f64)>,
    pub payload: P,
}

/// Why bytes could not be read back as a state.
#[derive(Clone, Debug, PartialEq)]
pub enum SnapshotError {
    TooShort(usize),
    BadMagic,
    UnsupportedVersion(u16),
    LengthMismatch { declared: usize, actual: usize },
    BadChecksum,
    ForeignModel(String),
    Malformed(&'static str),
}

impl SnapshotError {
    /// The message for the importer, naming the model `M`.
    pub fn describe<M: Model>(&self) -> String {
        let d = M::description();
        match self {
            SnapshotError::TooShort(n) => {
                format!("{n} bytes are too few for a {} FMU state", d.model_name)
            }
            SnapshotError::BadMagic => {
                format!("the bytes are not a {} FMU state (bad magic)", d.model_name)
            }
            SnapshotError::UnsupportedVersion(v) => format!(
                "FMU state format version {v} is not supported (this binary reads {VERSION})"
            ),
            SnapshotError::LengthMismatch { declared, actual } => {
                format!("FMU state declares {declared} payload bytes but holds {actual}")
            }
            SnapshotError::BadChecksum => {
                "FMU state checksum mismatch: the bytes are corrupted".into()
            }
            SnapshotError::ForeignModel(guid) => {
                format!("FMU state belongs to model {guid}, not {}", d.guid)
            }
            SnapshotError::Malformed(what) => format!("FMU state is malformed: {what}"),
        }
    }
}

/// CRC-32/IEEE (reflected, polynomial 0xEDB88320).
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = (crc >> 1) ^ (0xEDB8_8320 & (crc & 1).wrapping_neg());
        }
    }
    !crc
}

fn phase_code(phase: Phase) -> u8 {
    (phase as u16).trailing_zeros() as u8
}

fn phase_of(code: u8) -> Option<Phase> {
    Phase::ALL.into_iter().find(|p| phase_code(*p) == code)
}

impl<P> FmuState<P> {
    /// The explicit byte format.
    pub fn to_bytes<M: Model<Payload = P>>(&self) -> Vec<u8> {
        let guid = M::description().guid;
        let mut p = Vec::with_capacity(256);
        p.extend_from_slice(&(guid.len() as u16).to_le_bytes());
        p.extend_from_slice(guid.as_bytes());
        p.push(phase_code(self.phase));
        p.extend_from_slice(&self.start_time.to_le_bytes());
        p.push(self.stop_time.is_some() as u8);
        p.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        p.extend_from_slice(&self.clock.0.to_le_bytes());
        p.extend_from_slice(&self.clock.1.to_le_bytes());
        p.extend_from_slice(&self.clock.2.to_le_bytes());
        p.extend_from_slice(&self.clock.3.to_le_bytes());
        p.extend_from_slice(&(self.reals.len() as u16).to_le_bytes());
        for (vr, value, derivative) in &self.reals {
            p.extend_from_slice(&vr.to_le_bytes());
            p.extend_from_slice(&value.to_le_bytes());
            p.extend_from_slice(&derivative.to_le_bytes());
        }
        M::write_payload(&self.payload, &mut p);

        let mut bytes = Vec::with_capacity(HEADER + p.len() + TRAILER);
        bytes.extend_from_slice(&M::STATE_MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&0u16.to_le_bytes());
        bytes.extend_from_slice(&(p.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&p);
        let crc = crc32(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
        bytes
    }

    /// Reads the byte format back, checking every field; foreign or damaged bytes are refused.
    pub fn from_bytes<M: Model<Payload = P>>(bytes: &[u8]) -> Result<Self, SnapshotError> {
        if bytes.len() < HEADER + TRAILER {
            return Err(SnapshotError::TooShort(bytes.len()));
        }
        if bytes[..4] != M::STATE_MAGIC {
            return Err(SnapshotError::BadMagic);
        }
        let version = u16::from_le_bytes([bytes[4], bytes[5]]);
        if version != VERSION {
            return Err(SnapshotError::UnsupportedVersion(version));
        }
        let declared = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes")) as usize;
        let actual = bytes.len() - HEADER - TRAILER;
        if declared != actual {
            return Err(SnapshotError::LengthMismatch { declared, actual });
        }
        let (body, crc) = bytes.split_at(bytes.len() - TRAILER);
        if crc32(body) != u32::from_le_bytes(crc.try_into().expect("4 bytes")) {
            return Err(SnapshotError::BadChecksum);
        }
        let description = M::description();
        let mut r = Reader::new(&body[HEADER..]);
        let guid_len = r.u16()? as usize;
        let guid = String::from_utf8_lossy(r.take(guid_len)?).into_owned();
        if guid != description.guid {
            return Err(SnapshotError::ForeignModel(guid));
        }
        let phase = phase_of(r.u8()?).ok_or(SnapshotError::Malformed("unknown phase"))?;
        let start_time = r.f64()?;
        let stop_defined = r.flag()?;
        let stop = r.f64()?;
        let clock = (r.f64()?, r.f64()?, r.u64()?, r.f64()?);
        let count = r.u16()? as usize;
        let mut reals = Vec::with_capacity(count.min(r.remaining() / 20));
        for _ in 0..count {
            reals.push((r.u32()?, r.f64()?, r.f64()?));
        }
        if reals
            .iter()
            .map(|r| r.0)
            .ne(description.settable_reals().map(|v| v.value_reference))
        {
            return Err(SnapshotError::Malformed(
                "variable table differs from this model's",
            ));
        }
        // Only phases fmi2GetFMUstate saves in: never mid-step or after a fatal failure.
        let started = match phase {
            Phase::Instantiated | Phase::InitializationMode => false,
            Phase::StepInProgress | Phase::Fatal => {
                return Err(SnapshotError::Malformed("a phase no FMU state is saved in"));
            }
            _ => true,
        };
        let payload = M::read_payload(&mut r, started).map_err(SnapshotError::Malformed)?;
        if r.remaining() != 0 {
            return Err(SnapshotError::Malformed("trailing bytes"));
        }
        let finite = [start_time, stop, clock.0, clock.1, clock.3]
            .into_iter()
            .chain(reals.iter().flat_map(|r| [r.1, r.2]))
            .all(f64::is_finite);
        if !finite {
            return Err(SnapshotError::Malformed("non-finite value"));
        }
        // The clock counts steps exactly only up to 2^53, and its time must be a number.
        if clock.2 > 1 << 53 || !(clock.0 + clock.2 as f64 * clock.1).is_finite() {
            return Err(SnapshotError::Malformed("clock out of range"));
        }
        Ok(FmuState {
            phase,
            start_time,
            stop_time: stop_defined.then_some(stop),
            clock,
            reals,
            payload,
        })
    }
}

impl From<&'static str> for SnapshotError {
    fn from(what: &'static str) -> Self {
        SnapshotError::Malformed(what)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_ieee_check_value() {
        // The standard check value of CRC-32/IEEE for "123456789".
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn phase_codes_are_bit_numbers_and_read_back() {
        for (k, phase) in Phase::ALL.into_iter().enumerate() {
            assert_eq!(phase_code(phase), k as u8);
            assert_eq!(phase_of(k as u8), Some(phase));
        }
        assert_eq!(phase_of(9), None);
    }
}
