//! Draws the winch trade study's figure from the table the trade example writes:
//!
//! `cargo run -p tether-plot --example trade_figure -- TABLE.json OUT.svg`
//!
//! (the table: `cargo run --release -p tether-optim --example feedback_trade -- … --json
//! TABLE.json`; docs/feedback.md, "Trade study").

use std::process::ExitCode;

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [table, out] = args.as_slice() else {
        return Err("usage: trade_figure TABLE.json OUT.svg".into());
    };
    let bytes = std::fs::read(table).map_err(|e| format!("{table}: {e}"))?;
    let t: tether_plot::TradeTable =
        serde_json::from_slice(&bytes).map_err(|e| format!("{table}: {e}"))?;
    let svg = tether_plot::trade_svg(&t).map_err(|e| format!("{table}: {e}"))?;
    std::fs::write(out, svg).map_err(|e| format!("{out}: {e}"))?;
    eprintln!("wrote {out}");
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("trade_figure: {e}");
            ExitCode::FAILURE
        }
    }
}
