//! `write-model-description DIR [VERSION]`: writes `DIR/modelDescription.xml` and
//! `DIR/documentation/index.html` of the FMI 2.0 FMU (VERSION `2.0`, the default) or of the
//! FMI 3.0 FMU (VERSION `3.0`), and prints the GUID (the FMI 3.0 instantiation token is the
//! same string; one line on stdout).

use emlog_ins_model_description::FmiVersion;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args_os().skip(1);
    let usage = || {
        eprintln!("usage: write-model-description DIR [2.0|3.0]");
        ExitCode::from(2)
    };
    let (Some(dir), version, None) = (args.next(), args.next(), args.next()) else {
        return usage();
    };
    let version = match version.as_ref().map(|v| v.to_str()) {
        None | Some(Some("2.0")) => FmiVersion::V2,
        Some(Some("3.0")) => FmiVersion::V3,
        _ => return usage(),
    };
    let xml = match version {
        FmiVersion::V2 => emlog_ins_model_description::model_description_xml(),
        FmiVersion::V3 => emlog_ins_model_description::model_description_xml3(),
    };
    let dir = PathBuf::from(dir);
    let doc = dir.join("documentation");
    let result = std::fs::create_dir_all(&doc)
        .and_then(|()| std::fs::write(dir.join("modelDescription.xml"), &xml))
        .and_then(|()| {
            std::fs::write(
                doc.join("index.html"),
                emlog_ins_model_description::documentation_html_for(version),
            )
        });
    match result {
        Ok(()) => {
            println!("{}", emlog_ins_model_description::guid());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("write-model-description: {}: {e}", dir.display());
            ExitCode::FAILURE
        }
    }
}
