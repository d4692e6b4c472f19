//! The key expressions of one run: `aarl/<run id, 16 hex digits>/…`. The run id and the
//! sender live here rather than in the frames (see [`crate::wire`]); a receiver reads them
//! back from the key it got a sample on.

use crate::MAX_TAKERS;

/// The keys of run `run_id`.
#[derive(Debug, Clone)]
pub struct Keys {
    run_id: u64,
    root: String,
}

/// Who a liveliness token stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    Server,
    /// 0-based taker index and the N its key declares.
    Taker {
        me: usize,
        takers: usize,
    },
}

impl Keys {
    pub fn new(run_id: u64) -> Keys {
        Keys {
            run_id,
            root: format!("aarl/{run_id:016x}"),
        }
    }

    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    /// The server's observations for taker `i`.
    pub fn observation(&self, i: usize) -> String {
        format!("{}/obs/{i}", self.root)
    }

    /// Taker `i`'s argument messages (all its teammates subscribe).
    pub fn arguments(&self, i: usize) -> String {
        format!("{}/args/{i}", self.root)
    }

    pub fn all_arguments(&self) -> String {
        format!("{}/args/*", self.root)
    }

    /// Taker `i`'s actions.
    pub fn action(&self, i: usize) -> String {
        format!("{}/act/{i}", self.root)
    }

    pub fn all_actions(&self) -> String {
        format!("{}/act/*", self.root)
    }

    /// The server's stop.
    pub fn stop(&self) -> String {
        format!("{}/stop", self.root)
    }

    pub fn alive_server(&self) -> String {
        format!("{}/alive/server", self.root)
    }

    /// Taker `me`'s liveliness token; it names N so the server can refuse a taker of
    /// another setup.
    pub fn alive_taker(&self, me: usize, takers: usize) -> String {
        format!("{}/alive/taker/{me}/{takers}", self.root)
    }

    pub fn alive_all(&self) -> String {
        format!("{}/alive/**", self.root)
    }

    /// The last segment of a key under this run's `kind` (`obs`, `args`, `act`) as an index
    /// below [`MAX_TAKERS`], or `None` for any other key.
    pub fn index_in(&self, kind: &str, key: &str) -> Option<usize> {
        let rest = key.strip_prefix(&self.root)?.strip_prefix('/')?;
        let i = rest.strip_prefix(kind)?.strip_prefix('/')?;
        let i: usize = i.parse().ok()?;
        (i < MAX_TAKERS).then_some(i)
    }

    /// Whose liveliness token `key` is.
    pub fn peer(&self, key: &str) -> Option<Peer> {
        let rest = key.strip_prefix(&self.root)?.strip_prefix("/alive/")?;
        if rest == "server" {
            return Some(Peer::Server);
        }
        let mut parts = rest.strip_prefix("taker/")?.split('/');
        let me: usize = parts.next()?.parse().ok()?;
        let takers: usize = parts.next()?.parse().ok()?;
        (parts.next().is_none() && me < MAX_TAKERS).then_some(Peer::Taker { me, takers })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_name_their_run_and_sender() {
        let k = Keys::new(0xab);
        assert_eq!(k.arguments(2), "aarl/00000000000000ab/args/2");
        assert_eq!(k.index_in("args", &k.arguments(2)), Some(2));
        assert_eq!(k.index_in("act", &k.arguments(2)), None);
        assert_eq!(Keys::new(0xac).index_in("args", &k.arguments(2)), None);
        assert_eq!(k.index_in("args", "aarl/00000000000000ab/args/99"), None);
        assert_eq!(k.peer(&k.alive_server()), Some(Peer::Server));
        assert_eq!(
            k.peer(&k.alive_taker(1, 3)),
            Some(Peer::Taker { me: 1, takers: 3 })
        );
        assert_eq!(k.peer("aarl/00000000000000ab/alive/taker/x/3"), None);
    }
}
