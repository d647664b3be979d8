//! Status codes and logging, independent of the FMI version: the ABI layer supplies a [`Logger`]
//! that forwards to the importer's callback.

use crate::model_description::LOG_CATEGORIES;

/// Status of a call, ordered by severity (the FMI 2.0 and 3.0 codes share this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Where messages go: the importer's logger callback, through the ABI layer.
pub trait Logger: Send {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// A logger that drops everything (no callback given).
pub struct Silent;

impl Logger for Silent {
    fn log(&self, _: Status, _: &str, _: &str) {}
}

/// Category of a message; the names are the XML's `LogCategories`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusError,
}

impl Category {
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusError => "logStatusError",
        }
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The category a message of this status belongs to by default.
    pub fn of(status: Status) -> Category {
        match status {
            Status::Ok => Category::Events,
            Status::Warning | Status::Discard => Category::StatusWarning,
            Status::Error | Status::Fatal => Category::StatusError,
        }
    }
}

const ALL: u8 = 0b111;

/// Which messages reach the logger. Messages that explain a non-OK status always do, so that a
/// refused call is never silent; debug messages (events) only when logging is on for them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogFilter {
    logging_on: bool,
    enabled: u8,
}

impl LogFilter {
    pub fn new(logging_on: bool) -> Self {
        LogFilter {
            logging_on,
            enabled: ALL,
        }
    }

    /// `fmi2SetDebugLogging`: an empty list selects every category. Unknown names are refused
    /// (returned) and nothing changes.
    pub fn set<'a>(&mut self, logging_on: bool, categories: &[&'a str]) -> Result<(), &'a str> {
        let mut enabled = if categories.is_empty() { ALL } else { 0 };
        for &name in categories {
            enabled |= match name {
                "logAll" => ALL,
                "logEvents" => Category::Events.bit(),
                "logStatusWarning" => Category::StatusWarning.bit(),
                "logStatusError" => Category::StatusError.bit(),
                _ => return Err(name),
            };
        }
        debug_assert!(
            categories
                .iter()
                .all(|c| LOG_CATEGORIES.iter().any(|(n, _)| n == c))
        );
        *self = LogFilter {
            logging_on,
            enabled,
        };
        Ok(())
    }

    pub fn passes(&self, status: Status, category: Category) -> bool {
        status > Status::Ok || (self.logging_on && self.enabled & category.bit() != 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_category_name_is_declared_in_the_xml() {
        for c in [
            Category::Events,
            Category::StatusWarning,
            Category::StatusError,
        ] {
            assert!(LOG_CATEGORIES.iter().any(|(n, _)| *n == c.name()));
        }
        assert!(LOG_CATEGORIES.iter().any(|(n, _)| *n == "logAll"));
    }

    #[test]
    fn filter_selects_categories_and_refuses_unknown_names() {
        let mut f = LogFilter::new(false);
        assert!(!f.passes(Status::Ok, Category::Events));
        assert!(f.passes(Status::Error, Category::StatusError));
        f.set(true, &["logStatusError"]).unwrap();
        assert!(!f.passes(Status::Ok, Category::Events));
        f.set(true, &["logEvents"]).unwrap();
        assert!(f.passes(Status::Ok, Category::Events));
        assert_eq!(f.set(true, &["logEvents", "nonsense"]), Err("nonsense"));
        assert!(
            f.passes(Status::Ok, Category::Events),
            "a refused call changes nothing"
        );
    }
}
