//! The FMU variable table (work in progress).
