//! `write-model-description DIR`: writes `DIR/modelDescription.xml` and
//! `DIR/documentation/index.html` and prints the GUID (one line on stdout).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args_os().skip(1);
    let (Some(dir), None) = (args.next(), args.next()) else {
        eprintln!("usage: write-model-description DIR");
        return ExitCode::from(2);
    };
    let dir = PathBuf::from(dir);
    let doc = dir.join("documentation");
    let result = std::fs::create_dir_all(&doc)
        .and_then(|()| {
            std::fs::write(
                dir.join("modelDescription.xml"),
                emlog_ins_model_description::model_description_xml(),
            )
        })
        .and_then(|()| {
            std::fs::write(
                doc.join("index.html"),
                emlog_ins_model_description::documentation_html(),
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
