//! The GUID compiled into the binary (`build.rs`) is the one of the model description that
//! `tools/build-fmu` packages, and the one `fmi2Instantiate` and the serialized states check.

use emlog_ins_fmi_host::{header, FmiState, Fmu};
use emlog_ins_fmu::GUID;
use emlog_ins_model_description::{guid, model_description_xml};

#[test]
fn the_built_in_guid_is_the_model_descriptions() {
    assert_eq!(GUID, guid());
    assert!(
        model_description_xml().contains(&format!("guid=\"{GUID}\"")),
        "modelDescription.xml does not carry {GUID}"
    );
}

#[test]
fn serialized_states_carry_the_built_in_guid() {
    let f = Fmu::new("guid");
    let b = f.state_bytes();
    assert_eq!(header(&b), (FmiState::Instantiated, 0.0));
    let n = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    assert_eq!(&b[16..16 + n], GUID.as_bytes());
}
