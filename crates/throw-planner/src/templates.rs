//! The template library (§6): earlier throws and where they landed, so that planning for a new
//! target starts from the throw that landed nearest to it.

use std::path::Path;

use ballistic_fwd::ThrowConfiguration;
use serde::{Deserialize, Serialize};

use crate::correction::distance2;
use crate::error::DataError;
use crate::log::ThrowLog;
use crate::plan::ThrowPlan;

/// Version of the library's JSON format.
pub const LIBRARY_VERSION: u32 = 1;

/// A stored throw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Template {
    /// The configuration.
    pub configuration: ThrowConfiguration,
    /// Where it landed (measured for logged throws, the corrected prediction for plans) \[m\].
    pub landing: [f64; 2],
}

/// A set of templates, searched by landing point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateLibrary {
    version: u32,
    templates: Vec<Template>,
}

impl Default for TemplateLibrary {
    fn default() -> Self {
        TemplateLibrary {
            version: LIBRARY_VERSION,
            templates: Vec::new(),
        }
    }
}

impl TemplateLibrary {
    /// An empty library.
    pub fn new() -> TemplateLibrary {
        TemplateLibrary::default()
    }

    /// The templates, in the order added.
    pub fn templates(&self) -> &[Template] {
        &self.templates
    }

    /// Number of templates.
    pub fn len(&self) -> usize {
        self.templates.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.templates.is_empty()
    }

    /// Adds a throw that landed at `landing`.
    pub fn add(
        &mut self,
        configuration: ThrowConfiguration,
        landing: [f64; 2],
    ) -> Result<(), DataError> {
        if !landing.iter().all(|v| v.is_finite()) {
            return Err(DataError::NonFinite {
                what: "template landing".to_string(),
            });
        }
        self.templates.push(Template {
            configuration,
            landing,
        });
        Ok(())
    }

    /// Adds a plan with its corrected landing (where the planner expects the real ball).
    pub fn add_plan(&mut self, plan: &ThrowPlan) -> Result<(), DataError> {
        self.add(plan.configuration.clone(), plan.corrected_landing)
    }

    /// Adds every logged throw with its measured landing.
    pub fn extend_from_log(&mut self, log: &ThrowLog) {
        for e in log.entries() {
            self.templates.push(Template {
                configuration: e.configuration.clone(),
                landing: e.measured_landing,
            });
        }
    }

    /// A library of the logged throws.
    pub fn from_log(log: &ThrowLog) -> TemplateLibrary {
        let mut lib = TemplateLibrary::new();
        lib.extend_from_log(log);
        lib
    }

    /// The template whose landing is nearest to `target` (the first of equals), with its index.
    pub fn nearest(&self, target: [f64; 2]) -> Option<(usize, &Template)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, t) in self.templates.iter().enumerate() {
            let d = distance2(t.landing, target);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| (i, &self.templates[i]))
    }

    /// The library as JSON.
    pub fn to_json(&self) -> Result<String, DataError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Reads a library written by [`Self::to_json`].
    pub fn from_json(text: &str) -> Result<TemplateLibrary, DataError> {
        let lib: TemplateLibrary = serde_json::from_str(text)?;
        lib.validate()?;
        Ok(lib)
    }

    /// Checks a library read from a file: its version, and finite landings.
    pub(crate) fn validate(&self) -> Result<(), DataError> {
        if self.version != LIBRARY_VERSION {
            return Err(DataError::UnsupportedFileVersion {
                what: "template library",
                version: self.version,
                supported: LIBRARY_VERSION,
            });
        }
        for t in &self.templates {
            if !t.landing.iter().all(|v| v.is_finite()) {
                return Err(DataError::NonFinite {
                    what: "template landing".to_string(),
                });
            }
        }
        Ok(())
    }

    /// Writes the library to a JSON file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        crate::files::write_atomically(path.as_ref(), self.to_json()?.as_bytes())
    }

    /// Reads a library from a JSON file.
    pub fn load(path: impl AsRef<Path>) -> Result<TemplateLibrary, DataError> {
        TemplateLibrary::from_json(&crate::files::read_to_string(path.as_ref())?)
    }
}
