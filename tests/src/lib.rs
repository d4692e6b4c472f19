//! Helpers for the end-to-end tests in `tests/tests/`: locating the built binaries and running
//! them with bounded waits.
