mod cli;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    // Mesa's device-select layer prints "XDG_RUNTIME_DIR is invalid" when
    // that is unset (headless machines, CI); cablespace orders adapters
    // itself, so the layer is not needed. Set before any thread starts.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: single-threaded here, at the start of main.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
    // As early as possible: an interrupt before this point ends the process
    // by the default action of SIGINT (nothing written yet).
    cablespace::output::install_interrupt_cleanup();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return cli::parse_failure(e),
    };
    match cli::run(cli) {
        Ok(code) => code,
        Err(e) => {
            // An error caused by the interrupt handler's cleanup (an output
            // directory removed under us): the handler is about to end the
            // process with 130; let it, rather than exit 2 with a
            // misleading message.
            while cablespace::output::interrupted() {
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            // Never a panic: with standard error unwritable the exit code
            // is all that is left to say it.
            use std::io::Write as _;
            let mut err = std::io::stderr().lock();
            let _ = writeln!(err, "error: {e:#}");
            if let Some(hint) = cli::hint(&e) {
                let _ = writeln!(err, "hint: {hint}");
            }
            if cli::is_user_error(&e) { ExitCode::from(2) } else { ExitCode::FAILURE }
        }
    }
}
