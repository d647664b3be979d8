//! FMU states: a copy of everything that evolves or was set, and its explicit byte format.
//!
//! Layout (all little-endian), version 1:
//! ```text
//! magic  b"BGFS"           4 bytes
//! format version u16       2
//! reserved u16 (0)         2
//! payload length u32       4
//! payload                  n   (below)
//! CRC-32 (IEEE) u32        4   over everything before it
//! ```
//! Payload: GUID (u16 length + UTF-8), phase u8, start time f64, stop time flag u8 + f64, clock
//! (base f64, step f64, steps u64), variable count u16 then per settable Real (vr u32, value
//! f64, derivative f64), motion flag u8 then state 8 x f64, contact u8, transitions u64, and the
//! lifted-pads flag u8. Never a memory image: pointers and padding never leave the process.

use super::Phase;
use crate::model_description::{self as md, Causality, VariableKind};
use crate::physics::{Contact, Direction, STATES, State};
use crate::solver::Motion;

const MAGIC: &[u8; 4] = b"BGFS";
const VERSION: u16 = 1;
const HEADER: usize = 12;
const TRAILER: usize = 4;

/// The instance's state at one instant, as plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub phase: Phase,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub clock: (f64, f64, u64),
    /// Every settable Real: (value reference, value, first time derivative).
    pub reals: Vec<(u32, f64, f64)>,
    pub motion: Option<Motion>,
    pub lifted_pads_reported: bool,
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

impl std::fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SnapshotError::TooShort(n) => {
                write!(f, "{n} bytes are too few for a BrakeGroan FMU state")
            }
            SnapshotError::BadMagic => {
                write!(f, "the bytes are not a BrakeGroan FMU state (bad magic)")
            }
            SnapshotError::UnsupportedVersion(v) => {
                write!(
                    f,
                    "FMU state format version {v} is not supported (this binary reads {VERSION})"
                )
            }
            SnapshotError::LengthMismatch { declared, actual } => {
                write!(
                    f,
                    "FMU state declares {declared} payload bytes but holds {actual}"
                )
            }
            SnapshotError::BadChecksum => {
                write!(f, "FMU state checksum mismatch: the bytes are corrupted")
            }
            SnapshotError::ForeignModel(guid) => {
                write!(f, "FMU state belongs to model {guid}, not {}", md::GUID)
            }
            SnapshotError::Malformed(what) => write!(f, "FMU state is malformed: {what}"),
        }
    }
}

/// The settable Reals in XML order: the payload's variable table.
pub fn settable_reals() -> impl Iterator<Item = u32> {
    md::VARIABLES
        .iter()
        .filter(|v| v.kind == VariableKind::Real && v.causality != Causality::Output)
        .map(|v| v.value_reference)
}

fn crc32(bytes: &[u8]) -> u32 {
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
    use Phase::*;
    [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
    ]
    .into_iter()
    .find(|p| phase_code(*p) == code)
}

impl Snapshot {
    /// The explicit byte format.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut p = Vec::with_capacity(256);
        p.extend_from_slice(&(md::GUID.len() as u16).to_le_bytes());
        p.extend_from_slice(md::GUID.as_bytes());
        p.push(phase_code(self.phase));
        p.extend_from_slice(&self.start_time.to_le_bytes());
        p.push(self.stop_time.is_some() as u8);
        p.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        p.extend_from_slice(&self.clock.0.to_le_bytes());
        p.extend_from_slice(&self.clock.1.to_le_bytes());
        p.extend_from_slice(&self.clock.2.to_le_bytes());
        p.extend_from_slice(&(self.reals.len() as u16).to_le_bytes());
        for (vr, value, derivative) in &self.reals {
            p.extend_from_slice(&vr.to_le_bytes());
            p.extend_from_slice(&value.to_le_bytes());
            p.extend_from_slice(&derivative.to_le_bytes());
        }
        p.push(self.motion.is_some() as u8);
        let motion = self.motion.unwrap_or(Motion {
            state: State::zeros(),
            contact: Contact::Sticking,
            transitions: 0,
        });
        for v in motion.state.iter() {
            p.extend_from_slice(&v.to_le_bytes());
        }
        p.push(match motion.contact {
            Contact::Sticking => 0,
            Contact::Slipping(Direction::Forward) => 1,
            Contact::Slipping(Direction::Backward) => 2,
        });
        p.extend_from_slice(&motion.transitions.to_le_bytes());
        p.push(self.lifted_pads_reported as u8);

        let mut bytes = Vec::with_capacity(HEADER + p.len() + TRAILER);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&0u16.to_le_bytes());
        bytes.extend_from_slice(&(p.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&p);
        let crc = crc32(&bytes);
        bytes.extend_from_slice(&crc.to_le_bytes());
        bytes
    }

    /// Reads the byte format back, checking every field; foreign or damaged bytes are refused.
    pub fn from_bytes(bytes: &[u8]) -> Result<Snapshot, SnapshotError> {
        if bytes.len() < HEADER + TRAILER {
            return Err(SnapshotError::TooShort(bytes.len()));
        }
        if &bytes[..4] != MAGIC {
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
        let mut r = Reader(&body[HEADER..]);
        let guid_len = r.u16()? as usize;
        let guid = String::from_utf8_lossy(r.take(guid_len)?).into_owned();
        if guid != md::GUID {
            return Err(SnapshotError::ForeignModel(guid));
        }
        let phase = phase_of(r.u8()?).ok_or(SnapshotError::Malformed("unknown phase"))?;
        let start_time = r.f64()?;
        let stop_defined = r.flag()?;
        let stop = r.f64()?;
        let clock = (r.f64()?, r.f64()?, r.u64()?);
        let count = r.u16()? as usize;
        let mut reals = Vec::with_capacity(count);
        for _ in 0..count {
            reals.push((r.u32()?, r.f64()?, r.f64()?));
        }
        let expected: Vec<u32> = settable_reals().collect();
        if reals.iter().map(|r| r.0).ne(expected.iter().copied()) {
            return Err(SnapshotError::Malformed(
                "variable table differs from this model's",
            ));
        }
        let has_motion = r.flag()?;
        let mut state = State::zeros();
        for i in 0..STATES {
            state[i] = r.f64()?;
        }
        let contact = match r.u8()? {
            0 => Contact::Sticking,
            1 => Contact::Slipping(Direction::Forward),
            2 => Contact::Slipping(Direction::Backward),
            _ => return Err(SnapshotError::Malformed("unknown contact")),
        };
        let transitions = r.u64()?;
        let lifted_pads_reported = r.flag()?;
        if !r.0.is_empty() {
            return Err(SnapshotError::Malformed("trailing bytes"));
        }
        // Only combinations fmi2GetFMUstate produces: no state is saved mid-step or after a
        // fatal failure, and a motion exists exactly once initialization is over.
        let started = match phase {
            Phase::Instantiated | Phase::InitializationMode => false,
            Phase::StepInProgress | Phase::Fatal => {
                return Err(SnapshotError::Malformed("a phase no FMU state is saved in"));
            }
            _ => true,
        };
        if started != has_motion {
            return Err(SnapshotError::Malformed(
                "phase and motion do not fit together",
            ));
        }
        let finite = [start_time, stop, clock.0, clock.1]
            .into_iter()
            .chain(reals.iter().flat_map(|r| [r.1, r.2]))
            .chain(state.iter().copied())
            .all(f64::is_finite);
        if !finite {
            return Err(SnapshotError::Malformed("non-finite value"));
        }
        // The clock counts steps exactly only up to 2^53, and its time must be a number.
        if clock.2 > 1 << 53 || !(clock.0 + clock.2 as f64 * clock.1).is_finite() {
            return Err(SnapshotError::Malformed("clock out of range"));
        }
        Ok(Snapshot {
            phase,
            start_time,
            stop_time: stop_defined.then_some(stop),
            clock,
            reals,
            motion: has_motion.then_some(Motion {
                state,
                contact,
                transitions,
            }),
            lifted_pads_reported,
        })
    }
}

struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], SnapshotError> {
        if self.0.len() < n {
            return Err(SnapshotError::Malformed("payload ends early"));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], SnapshotError> {
        Ok(self.take(N)?.try_into().expect("N bytes"))
    }
    fn u8(&mut self) -> Result<u8, SnapshotError> {
        Ok(self.take(1)?[0])
    }
    fn flag(&mut self) -> Result<bool, SnapshotError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(SnapshotError::Malformed("flag is neither 0 nor 1")),
        }
    }
    fn u16(&mut self) -> Result<u16, SnapshotError> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, SnapshotError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, SnapshotError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, SnapshotError> {
        Ok(f64::from_le_bytes(self.array()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Snapshot {
        Snapshot {
            phase: Phase::StepComplete,
            start_time: 0.0,
            stop_time: Some(2.0),
            clock: (0.5, 1e-4, 1234),
            reals: settable_reals()
                .map(|vr| (vr, vr as f64 * 0.5, 0.25))
                .collect(),
            motion: Some(Motion {
                state: State::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]),
                contact: Contact::Slipping(Direction::Backward),
                transitions: 17,
            }),
            lifted_pads_reported: true,
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let s = sample();
        assert_eq!(Snapshot::from_bytes(&s.to_bytes()).unwrap(), s);
    }

    #[test]
    fn crc32_matches_the_ieee_check_value() {
        // The standard check value of CRC-32/IEEE for "123456789".
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn states_the_fmu_never_saves_are_refused() {
        let mut mid_step = sample();
        mid_step.phase = Phase::StepInProgress;
        let mut no_motion = sample();
        no_motion.motion = None;
        let mut early_motion = sample();
        early_motion.phase = Phase::Instantiated;
        for s in [mid_step, no_motion, early_motion] {
            assert!(Snapshot::from_bytes(&s.to_bytes()).is_err(), "{s:?}");
        }
    }

    #[test]
    fn damaged_bytes_are_refused() {
        let bytes = sample().to_bytes();
        for cut in [0, 3, 11, 16, bytes.len() - 1] {
            assert!(
                Snapshot::from_bytes(&bytes[..cut]).is_err(),
                "truncated at {cut}"
            );
        }
        for i in 0..bytes.len() {
            let mut flipped = bytes.clone();
            flipped[i] ^= 0x10;
            assert!(Snapshot::from_bytes(&flipped).is_err(), "bit flip at {i}");
        }
        let mut foreign = bytes.clone();
        foreign[0] = b'X';
        assert_eq!(Snapshot::from_bytes(&foreign), Err(SnapshotError::BadMagic));
    }
}
