//! `tether-opt verify`: check laws over the whole manoeuvre (exact extrema, not samples) and
//! exit 0 when every requirement of every file holds, 1 when any fails, 2 for invalid input;
//! the report as JSON, text, JUnit XML or GitHub workflow annotations.

use std::fmt::Write as _;

use clap::ValueEnum;
use tether_api::VerifyReport;

use crate::exit::{self, say};
use crate::input::{api_exit, load_document};
use crate::output::{self, Output};

/// How the report is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// The JSON report (one object, or a list for several files).
    Json,
    /// One line per file and per requirement.
    Text,
    /// A JUnit XML report: one test case per file × requirement.
    Junit,
    /// GitHub Actions workflow commands (`::error file=…,title=…::…`).
    Github,
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}

/// GitHub's escaping of a workflow command's property (`%`, CR, LF, `:` and `,`) or message.
fn gh_escape(s: &str, property: bool) -> String {
    let mut out = s
        .replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A");
    if property {
        out = out.replace(':', "%3A").replace(',', "%2C");
    }
    out
}

/// A JUnit XML report of several files' checks.
pub fn junit(reports: &[VerifyReport]) -> String {
    let cases: Vec<Vec<(String, bool, String)>> = reports.iter().map(|r| r.cases()).collect();
    let tests: usize = cases.iter().map(Vec::len).sum();
    let failures: usize = cases.iter().flatten().filter(|c| !c.1).count();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<testsuites name=\"tether-opt verify\" tests=\"{tests}\" failures=\"{failures}\">"
    );
    for (r, cs) in reports.iter().zip(&cases) {
        let f = cs.iter().filter(|c| !c.1).count();
        let file = xml_escape(r.config());
        let _ = writeln!(
            s,
            "  <testsuite name=\"{file}\" tests=\"{}\" failures=\"{f}\">",
            cs.len()
        );
        for (name, ok, msg) in cs {
            let _ = write!(
                s,
                "    <testcase classname=\"{file}\" name=\"{}\"",
                xml_escape(name)
            );
            if *ok {
                s.push_str("/>\n");
            } else {
                let _ = writeln!(
                    s,
                    ">\n      <failure message=\"{m}\">{m}</failure>\n    </testcase>",
                    m = xml_escape(msg)
                );
            }
        }
        s.push_str("  </testsuite>\n");
    }
    s.push_str("</testsuites>\n");
    s
}

/// GitHub workflow commands: an error per failing requirement, a notice per file that passes.
pub fn github(reports: &[VerifyReport]) -> String {
    let mut s = String::new();
    for r in reports {
        let file = gh_escape(r.config(), true);
        let failing: Vec<_> = r.cases().into_iter().filter(|c| !c.1).collect();
        if failing.is_empty() {
            let _ = writeln!(
                s,
                "::notice file={file},title=tether-opt verify::all requirements hold"
            );
        }
        for (name, _, msg) in failing {
            let _ = writeln!(
                s,
                "::error file={file},title={}::{}",
                gh_escape(&format!("tether-opt verify: {name}"), true),
                gh_escape(&msg, false)
            );
        }
    }
    s
}

fn text(reports: &[VerifyReport]) -> String {
    let mut s = String::new();
    for r in reports {
        let _ = writeln!(
            s,
            "{}: {}",
            r.config(),
            if r.ok() { "ok" } else { "FAILED" }
        );
        for (name, ok, msg) in r.cases() {
            let _ = writeln!(s, "  {} {name}: {msg}", if ok { "ok  " } else { "FAIL" });
        }
    }
    s
}

/// Runs `verify` on `files` and returns the exit code.
pub fn run(files: &[String], out: Option<String>, format: Format) -> anyhow::Result<u8> {
    output::check_targets(&[("--out", out.as_deref())])?;
    // Every input is read and checked for validity before any is verified.
    let mut docs = Vec::new();
    for f in files {
        docs.push(load_document(f)?);
    }
    let mut reports = Vec::new();
    for (name, doc) in &docs {
        let r =
            tether_api::verify(name, doc, &tether_api::Silent).map_err(|e| api_exit(name, e))?;
        reports.push(r);
    }
    let contents = match format {
        Format::Json if reports.len() == 1 => output::json(&reports[0])?,
        Format::Json => output::json(&reports)?,
        Format::Text => text(&reports),
        Format::Junit => junit(&reports),
        Format::Github => github(&reports),
    };
    output::write_all(&[Output {
        path: out.unwrap_or_else(|| "-".into()),
        contents,
    }])?;
    let mut code = 0;
    for r in &reports {
        match r.failure() {
            None => say(format_args!(
                "{}: verified: all {} requirements hold ({})",
                r.config(),
                r.cases().len(),
                match r {
                    VerifyReport::Rigid(_) => "rigid tether, on [0, t_k]",
                    VerifyReport::Scenarios(_) => "viscoelastic tether, every scenario × form",
                }
            )),
            Some(why) => {
                say(format_args!("{}: FAILED: {why}", r.config()));
                code = exit::FAILED;
            }
        }
    }
    Ok(code)
}
