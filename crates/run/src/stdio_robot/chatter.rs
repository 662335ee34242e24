//! What a robot may say in its readings' `events`: bounded, so that a robot
//! flooding them cannot grow mend's memory and log without bound (731 MB
//! and a 273 MB log in 15 s, before), and the log says what was dropped.

use crate::events::EventKind;

/// Events kept from one reading.
pub(super) const PER_READING: usize = 8;
/// Characters kept of one event (longer ones are cut, and say so).
pub(super) const MAX_CHARS: usize = 500;
/// Events kept over a whole run.
pub(super) const PER_RUN: usize = 10_000;

/// The robot's events kept so far.
#[derive(Debug, Default)]
pub(super) struct Chatter {
    kept: usize,
    /// Whether the run's budget running out has been said.
    said_full: bool,
}

impl Chatter {
    /// Turns one reading's `texts` into events, within the bounds, with one
    /// more event saying what was dropped.
    pub(super) fn keep(&mut self, texts: Vec<String>, events: &mut Vec<EventKind>) {
        let offered = texts.len();
        let room = PER_READING.min(PER_RUN.saturating_sub(self.kept));
        for text in texts.into_iter().take(room) {
            events.push(EventKind::RobotSaid { text: cut(text) });
        }
        let kept = offered.min(room);
        self.kept += kept;
        let dropped = offered - kept;
        if dropped == 0 {
            return;
        }
        if self.kept >= PER_RUN {
            if !self.said_full {
                self.said_full = true;
                events.push(EventKind::RobotSaid {
                    text: format!("mend keeps at most {PER_RUN} robot events a run: the rest are dropped"),
                });
            }
        } else {
            events.push(EventKind::RobotSaid {
                text: format!(
                    "{dropped} more robot event(s) of this reading dropped (at most {PER_READING} a reading)"
                ),
            });
        }
    }
}

/// `text` cut to [`MAX_CHARS`] characters, saying how long it was.
fn cut(text: String) -> String {
    match text.char_indices().nth(MAX_CHARS) {
        None => text,
        Some((at, _)) => format!("{}... ({} characters in all)", &text[..at], text.chars().count()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn said(events: &[EventKind]) -> Vec<&str> {
        events
            .iter()
            .filter_map(|e| match e {
                EventKind::RobotSaid { text } => Some(text.as_str()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_flood_is_bounded_and_says_what_was_dropped() {
        let mut c = Chatter::default();
        let mut events = Vec::new();
        c.keep((0..20).map(|i| format!("e{i}")).collect(), &mut events);
        let s = said(&events);
        assert_eq!(s.len(), PER_READING + 1);
        assert_eq!(s[PER_READING], "12 more robot event(s) of this reading dropped (at most 8 a reading)");
        let mut events = Vec::new();
        c.keep(vec!["x".repeat(10 * MAX_CHARS)], &mut events);
        assert!(said(&events)[0].ends_with("... (5000 characters in all)"));
        assert!(said(&events)[0].len() < MAX_CHARS + 40);
        // The run's budget: once spent, one event says so, then silence.
        let mut total = Vec::new();
        for _ in 0..(2 * PER_RUN / PER_READING) {
            c.keep((0..PER_READING).map(|_| "e".to_string()).collect(), &mut total);
        }
        let s = said(&total);
        assert!(s.len() <= PER_RUN + 1, "{}", s.len());
        assert_eq!(s.iter().filter(|t| t.contains("at most 10000 robot events a run")).count(), 1);
    }

    #[test]
    fn a_quiet_robot_loses_nothing() {
        let mut c = Chatter::default();
        let mut events = Vec::new();
        c.keep(vec!["bumper hit".into(), "battery 40 %".into()], &mut events);
        assert_eq!(said(&events), ["bumper hit", "battery 40 %"]);
    }
}
