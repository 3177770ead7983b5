//! `crosswind`: a thin shell over the library; it only formats errors and
//! picks the exit status (2 = bad input, 1 = failure while running).

fn main() {
    crosswind_campaign::runner::install_interrupt_handler();
    let code = match crosswind_campaign::cli::main() {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e:#}");
            e.exit_code()
        }
    };
    std::process::exit(code);
}
