//! Progress reporting without a terminal library in the signatures: the
//! library reports through [`Progress`]; the binary draws it (an
//! `indicatif` bar implements it), tests and nested work pass [`Silent`].

/// Where long work reports how far it is.
pub trait Progress: Sync {
    /// The amount of work (nodes, rows, variants) this stage will do.
    fn set_length(&self, len: u64);
    /// The work done so far.
    fn set_position(&self, pos: u64);
    /// Report `delta` more units done.
    fn inc(&self, delta: u64);
    /// The length set last, if any.
    fn length(&self) -> Option<u64>;
    /// Name the stage being worked on.
    fn set_message(&self, _message: &str) {}
}

/// Reports nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn set_length(&self, _: u64) {}
    fn set_position(&self, _: u64) {}
    fn inc(&self, _: u64) {}
    fn length(&self) -> Option<u64> {
        None
    }
}

impl Progress for indicatif::ProgressBar {
    fn set_length(&self, len: u64) {
        indicatif::ProgressBar::set_length(self, len)
    }
    fn set_position(&self, pos: u64) {
        indicatif::ProgressBar::set_position(self, pos)
    }
    fn inc(&self, delta: u64) {
        indicatif::ProgressBar::inc(self, delta)
    }
    fn length(&self) -> Option<u64> {
        indicatif::ProgressBar::length(self)
    }
    fn set_message(&self, message: &str) {
        indicatif::ProgressBar::set_message(self, message.to_string())
    }
}
