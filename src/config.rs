//! Config files: the JSON schema of `simulate`, `solve` and `verify` inputs, parsed with the
//! path of any bad key, and turned into validated library inputs.

use serde::{Deserialize, Serialize};
use tether_sim::{InitialState, LawSpec, LengthLaw, SimSettings, SystemParams, TensionForm};

use crate::exit::{invalid, Exit};

/// The `system` section is the library's [`SystemParams`] (its `tether` nested).
pub type SystemConfig = SystemParams;

/// Validation of the `system` section with its config path.
pub trait SystemSection {
    /// The validated parameters; errors name `system.…`.
    fn params(&self) -> Result<SystemParams, Exit>;
}

impl SystemSection for SystemParams {
    fn params(&self) -> Result<SystemParams, Exit> {
        self.validate().map_err(|e| invalid(e.within("system")))?;
        Ok(*self)
    }
}

/// A whole config file. Each command reads the sections it needs; unknown keys anywhere are
/// rejected with their path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The two-body system (default: Table 1).
    #[serde(default)]
    pub system: SystemConfig,
    /// The length law (default: the paper's law (8)).
    #[serde(default)]
    pub law: Option<LawSpec>,
    /// The initial state (default: x1 = L0, x2 = 0, at rest — the paper's (14)).
    #[serde(default)]
    pub initial_state: Option<InitialState>,
    /// Simulation settings (every field has a default).
    #[serde(default)]
    pub simulation: SimSettings,
    /// Optimisation settings, for `solve` and `pareto`.
    #[serde(default)]
    pub optimise: Option<serde_json::Value>,
    /// Verification requirements, for `verify`.
    #[serde(default)]
    pub verify: Option<serde_json::Value>,
}

/// A simulation ready to run.
#[derive(Debug, Clone)]
pub struct SimInput {
    /// Validated parameters.
    pub params: SystemParams,
    /// Tension form.
    pub form: TensionForm,
    /// The law.
    pub law: LengthLaw,
    /// The spec of the law (for echoing).
    pub law_spec: LawSpec,
    /// Initial state.
    pub initial: InitialState,
    /// Settings.
    pub settings: SimSettings,
}

impl Config {
    /// The law spec, defaulting to law (8).
    pub fn law_spec(&self) -> LawSpec {
        self.law.clone().unwrap_or_else(LawSpec::paper_law8)
    }

    /// Validates everything `simulate` needs, naming the JSON path of the first bad value.
    pub fn sim_input(&self) -> Result<SimInput, Exit> {
        let params = self.system.params()?;
        let law_spec = self.law_spec();
        let initial = self
            .initial_state
            .unwrap_or_else(|| InitialState::at_rest(params.initial_length_m));
        initial
            .validate()
            .map_err(|e| invalid(e.within("initial_state")))?;
        // `build` names full config paths (`law.…`, `initial_state.…`); the elastic
        // feedforward law needs the system and the capture state.
        let law = LengthLaw::build(&law_spec, &params, &initial).map_err(invalid)?;
        self.simulation
            .validate()
            .map_err(|e| invalid(e.within("simulation")))?;
        Ok(SimInput {
            params,
            form: self.system.tether.tension,
            law,
            law_spec,
            initial,
            settings: self.simulation,
        })
    }
}

/// Parses a JSON document into `T`, reporting the path of a bad key or value
/// (`system.tug_mass_kg: invalid type: string "x", expected f64`).
pub fn parse<T: serde::de::DeserializeOwned>(text: &str, source: &str) -> Result<T, Exit> {
    // serde would accept a JSON array as a struct's fields in order; a config is an object.
    if let Some(c) = text.trim_start().chars().next() {
        if c != '{' {
            return Err(Exit::input(format!(
                "{source}: expected a JSON object at the top level, found `{c}`"
            )));
        }
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = if path.is_empty() || path == "." || path == "?" {
            format!("{source}: {inner}")
        } else {
            format!("{source}: {path}: {inner}")
        };
        Exit::input(msg)
    })
}

/// Reads a file (or stdin for `-`) to a string.
pub fn read_source(path: &str) -> Result<String, Exit> {
    if path == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| Exit::input(format!("stdin: {e}")))?;
        Ok(s)
    } else {
        std::fs::read_to_string(path).map_err(|e| Exit::input(format!("{path}: {e}")))
    }
}

/// Parses an optional config section (a JSON value kept raw by [`Config`]) into `T`, the
/// default when the section is absent; a bad key is named with its full path
/// (`optimise.terms: invalid type: string "x", expected usize`).
pub fn section<T: serde::de::DeserializeOwned + Default>(
    value: Option<&serde_json::Value>,
    name: &str,
    source: &str,
) -> Result<T, Exit> {
    let Some(v) = value else {
        return Ok(T::default());
    };
    serde_path_to_error::deserialize(v.clone()).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path.is_empty() || path == "." || path == "?" {
            Exit::input(format!("{source}: {name}: {inner}"))
        } else {
            Exit::input(format!("{source}: {name}.{path}: {inner}"))
        }
    })
}

/// Rewrites the library's `settings.` / `requirements.` field prefixes to the config
/// section the user wrote (`optimise.`, `verify.`).
pub fn in_section(message: &str, library_prefix: &str, section: &str) -> String {
    match message.strip_prefix(library_prefix) {
        Some(rest) => format!("{section}.{rest}"),
        None => message.to_string(),
    }
}

/// A config from a path (`None`: the built-in default), with the name shown in messages.
pub fn load_config(path: Option<&str>) -> Result<(String, Config), Exit> {
    match path {
        None => Ok(("default".into(), Config::default())),
        Some(p) => {
            let text = read_source(p)?;
            let name = if p == "-" {
                "stdin".to_string()
            } else {
                p.to_string()
            };
            Ok((name.clone(), parse::<Config>(&text, &name)?))
        }
    }
}
