//! The aarl field server as a library: an rcssserver-faithful simulation of N-Takeaway with
//! the keepaway framework's hand-coded keepers and takers. No I/O, no clock.
