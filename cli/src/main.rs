//! `gcfseg`: see `gcfseg --help`, and the crate's `app` module.

fn main() {
    std::process::exit(gcfseg_cli::app::run(std::env::args_os()));
}
