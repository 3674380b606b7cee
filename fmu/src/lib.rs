//! FMI 2.0 exports (work in progress).
