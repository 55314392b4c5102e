//! Toasts that stay readable when many things go wrong at once: a long
//! message is wrapped and cut to a few lines (the log keeps the whole text),
//! and a burst of failures (a folder of bad files dropped at once) becomes
//! one toast that counts them instead of a stack that covers the views.

use std::time::{Duration, Instant};

/// Failures this close together count as one burst.
pub const BURST_WINDOW: Duration = Duration::from_secs(20);
/// From this many failures in a window on, one summary toast is shown.
pub const BURST_FROM: usize = 3;
/// Lines of a toast at most; the log has the rest.
const MAX_LINES: usize = 4;

/// What to show for one more failure.
#[derive(Debug, PartialEq, Eq)]
pub enum Show {
    /// A toast of its own, with this (wrapped) text.
    One(String),
    /// Replace the error toasts with one summary of the burst.
    Summary(String),
}

/// Counts failures in the current burst.
#[derive(Debug, Default)]
pub struct Burst {
    times: Vec<Instant>,
}

impl Burst {
    /// Record a failure at `now` with `text`, wrapped to `chars` a line.
    pub fn failure(&mut self, now: Instant, text: &str, chars: usize) -> Show {
        self.times
            .retain(|t| now.saturating_duration_since(*t) < BURST_WINDOW);
        self.times.push(now);
        let n = self.times.len();
        if n >= BURST_FROM {
            let last = wrap(text, chars, 2);
            Show::Summary(format!(
                "{n} files could not be opened or read in the last {} s: see the log (View menu, Log)\nlast: {last}",
                BURST_WINDOW.as_secs()
            ))
        } else {
            Show::One(wrap(text, chars, MAX_LINES))
        }
    }
}

/// `text` broken at spaces (or inside words longer than a line) into lines
/// of at most `chars` characters, at most `lines` of them; a cut ends in
/// "… (the log has all of it)".
pub fn wrap(text: &str, chars: usize, lines: usize) -> String {
    let chars = chars.max(16);
    let mut out: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let mut word: Vec<char> = word.chars().collect();
        loop {
            let used = line.chars().count();
            let room = if used == 0 {
                chars
            } else {
                chars.saturating_sub(used + 1)
            };
            if word.len() <= room {
                if used > 0 {
                    line.push(' ');
                }
                line.extend(word.iter());
                break;
            }
            if used > 0 {
                out.push(std::mem::take(&mut line));
                continue;
            }
            // A word longer than a line (a path): split it.
            let rest = word.split_off(chars);
            out.push(word.iter().collect());
            word = rest;
        }
    }
    if !line.is_empty() {
        out.push(line);
    }
    if out.len() > lines {
        out.truncate(lines);
        if let Some(l) = out.last_mut() {
            l.push_str(" … (the log has all of it)");
        }
    }
    out.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_messages_wrap_and_are_cut() {
        let path = "/data/".to_string() + &"x".repeat(100) + ".nii";
        let msg =
            format!("could not open {path}: NIfTI vox_offset 1e20 is not a valid byte offset");
        let w = wrap(&msg, 40, 4);
        assert!(w.lines().all(|l| l.chars().count() <= 40 + 28), "{w}");
        assert!(w.lines().count() <= 4);
        assert!(w.ends_with("(the log has all of it)"), "{w}");
        assert_eq!(wrap("a short one", 40, 4), "a short one");
    }

    #[test]
    fn a_burst_becomes_one_summary() {
        let mut b = Burst::default();
        let t = Instant::now();
        assert!(matches!(b.failure(t, "bad 1", 60), Show::One(_)));
        assert!(matches!(
            b.failure(t + Duration::from_secs(1), "bad 2", 60),
            Show::One(_)
        ));
        let mut last = Show::One(String::new());
        for i in 3..=44 {
            last = b.failure(t + Duration::from_millis(400 * i), &format!("bad {i}"), 60);
        }
        match last {
            Show::Summary(s) => {
                assert!(s.starts_with("44 files could not be opened"), "{s}");
                assert!(s.contains("bad 44"), "{s}");
            }
            other => panic!("{other:?}"),
        }
        // After a quiet spell, one failure is one toast again.
        let later = t + Duration::from_secs(120);
        assert!(matches!(b.failure(later, "bad", 60), Show::One(_)));
    }
}
