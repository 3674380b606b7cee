//! `EmLogInsSolution` grows by appending: a caller built against the version-7 header (whose
//! solution ends with `kf` as it was then, `bad_inputs` its last member) passes that smaller
//! `struct_size` and gets those members, and no byte beyond them is written.

mod common;

use common::*;
use emlog_ins::solution::SOLUTION_SIZE_V7;
use emlog_ins::EmLogInsStatus::*;
use emlog_ins::*;
use emlog_ins_core::solution::KfSolution;
use std::mem::{offset_of, size_of};

#[test]
fn a_version_7_solution_is_filled_up_to_kf_and_nothing_beyond() {
    let (cfg, samples) = scenario(5, 20.0);
    let ins = new_handle(&cfg);
    for s in &samples {
        assert_eq!(step(ins, s), EMLOG_INS_OK);
    }
    let full = solution(ins);
    assert!(full.aid.log.used > 0, "the log was fused");
    // Version 7's kf ended with bad_inputs; version 9 appended heading_hypotheses and aligned.
    assert_eq!(
        SOLUTION_SIZE_V7 as usize,
        offset_of!(EmLogInsSolution, kf) + offset_of!(KfSolution, heading_hypotheses)
    );
    assert!((SOLUTION_SIZE_V7 as usize) < size_of::<EmLogInsSolution>());
    // A buffer of the full size, marked, given the version-7 size.
    let mut buf = vec![0xA5u8; size_of::<EmLogInsSolution>()];
    buf[..4].copy_from_slice(&SOLUTION_SIZE_V7.to_ne_bytes());
    let st = unsafe { emlog_ins_solution(ins, buf.as_mut_ptr().cast()) };
    assert_eq!(st, EMLOG_INS_OK);
    let n = SOLUTION_SIZE_V7 as usize;
    assert!(
        buf[n..].iter().all(|&b| b == 0xA5),
        "written beyond the v7 struct"
    );
    assert_eq!(&buf[..4], &SOLUTION_SIZE_V7.to_ne_bytes());
    // The bytes beyond (0xA5, no valid bool) zeroed, so that the buffer reads as a solution.
    buf[n..].fill(0);
    // SAFETY: the buffer holds a full solution's bytes (the first n the library's, the rest
    // zero: valid values of every member).
    let got: EmLogInsSolution = unsafe { std::ptr::read_unaligned(buf.as_ptr().cast()) };
    assert_eq!(
        (got.time, got.nav, got.est),
        (full.time, full.nav, full.est)
    );
    assert_eq!(got.sigma, full.sigma);
    // kf's version-7 members (those after it were zeroed in the buffer before reading).
    let v7_kf = KfSolution {
        heading_hypotheses: 0,
        aligned: false,
        ..full.kf
    };
    assert_eq!(got.kf, v7_kf);
    // Any other size is still refused, and nothing is written.
    for size in [SOLUTION_SIZE_V7 - 8, SOLUTION_SIZE_V7 + 8] {
        let mut buf = vec![0u8; size_of::<EmLogInsSolution>()];
        buf[..4].copy_from_slice(&size.to_ne_bytes());
        let st = unsafe { emlog_ins_solution(ins, buf.as_mut_ptr().cast()) };
        assert_eq!(st, EMLOG_INS_ERROR_VERSION_MISMATCH);
        assert!(buf[4..].iter().all(|&b| b == 0));
    }
    unsafe { emlog_ins_free(ins) };
}
