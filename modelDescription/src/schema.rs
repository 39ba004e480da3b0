//! The FMI 2.0 modelDescription schema as serde types, filled from the variable table.

use gpsins::fmi2::{
    Causality, Initial, VarType, Variability, Variable, GUID, LOG_CATEGORIES, MODEL_IDENTIFIER, MODEL_NAME,
    UNITS, VARIABLES,
};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    units: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "VendorAnnotations")]
    vendor: VendorAnnotations,
    #[serde(rename = "ModelVariables")]
    variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_management: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit", skip_serializing_if = "Option::is_none")]
    base: Option<BaseUnit>,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
    #[serde(rename = "@factor", skip_serializing_if = "is_one")]
    factor: f64,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<LogCategory>,
}

#[derive(Serialize)]
struct LogCategory {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: f64,
    #[serde(rename = "@stopTime")]
    stop: f64,
    #[serde(rename = "@stepSize")]
    step: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: usize,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    ty: TypeElement,
}

/// `<VendorAnnotations><Tool name="gpsins"><Groups><Variable name="..." group="..."/>...`: each
/// variable's group, in the model-level vendor annotation of FMI 2.0. (Not as an
/// `<Annotations>` element of each ScalarVariable, which the standard allows too: importers
/// that read ScalarVariable strictly, such as the rust-fmi crate, refuse that one.)
#[derive(Serialize)]
struct VendorAnnotations {
    #[serde(rename = "Tool")]
    tool: Tool,
}

/// The schema allows one element in a Tool: the list is wrapped in `<Groups>`.
#[derive(Serialize)]
struct Tool {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Groups")]
    groups: Groups,
}

#[derive(Serialize)]
struct Groups {
    #[serde(rename = "Variable")]
    variables: Vec<GroupedVariable>,
}

#[derive(Serialize)]
struct GroupedVariable {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@group")]
    group: &'static str,
}

#[derive(Serialize)]
enum TypeElement {
    Real(RealType),
    Integer(NumberType),
    Boolean(BooleanType),
}

#[derive(Serialize)]
struct RealType {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<f64>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<f64>,
}

#[derive(Serialize)]
struct NumberType {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i64>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<i64>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<i64>,
}

#[derive(Serialize)]
struct BooleanType {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<bool>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    /// Outputs are computed in fmi2DoStep only, so none depends directly on an input (no
    /// direct feedthrough); initial unknowns omit the list, i.e. depend on all parameters.
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<&'static str>,
}

fn scalar(vr: usize, v: &Variable) -> ScalarVariable {
    let ty = match v.ty {
        VarType::Real => TypeElement::Real(RealType { unit: v.unit, start: v.start, min: v.min, max: v.max }),
        VarType::Integer => TypeElement::Integer(NumberType {
            start: v.start.map(|x| x as i64),
            min: v.min.map(|x| x as i64),
            max: v.max.map(|x| x as i64),
        }),
        VarType::Boolean => TypeElement::Boolean(BooleanType { start: v.start.map(|x| x != 0.0) }),
    };
    ScalarVariable {
        name: v.name,
        value_reference: vr,
        description: v.description,
        causality: match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        },
        variability: match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        },
        initial: v.initial.map(|i| match i {
            Initial::Exact => "exact",
            Initial::Calculated => "calculated",
        }),
        ty,
    }
}

fn model() -> ModelDescription {
    let outputs: Vec<usize> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1) // ModelStructure indices are 1-based positions in ModelVariables
        .collect();
    ModelDescription {
        fmi_version: "2.0",
        model_name: MODEL_NAME,
        guid: GUID,
        description: "GPS/INS navigation filter: free inertial, uncoupled, loosely and tightly coupled",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: "gpsins model-description",
        naming: "flat",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: MODEL_IDENTIFIER,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_management: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        units: UnitDefinitions {
            units: UNITS
                .iter()
                .map(|u| Unit {
                    name: u.name,
                    base: u.base.map(|[kg, m, s, rad]| BaseUnit { kg, m, s, rad, factor: u.factor }),
                })
                .collect(),
        },
        log_categories: LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|&(name, description)| LogCategory { name, description })
                .collect(),
        },
        default_experiment: DefaultExperiment { start: 0.0, stop: 60.0, step: 0.01 },
        vendor: VendorAnnotations {
            tool: Tool {
                name: MODEL_IDENTIFIER,
                groups: Groups {
                    variables: VARIABLES
                        .iter()
                        .map(|v| GroupedVariable { name: v.name, group: v.group.name() })
                        .collect(),
                },
            },
        },
        variables: ModelVariables {
            variables: VARIABLES.iter().enumerate().map(|(i, v)| scalar(i, v)).collect(),
        },
        structure: ModelStructure {
            outputs: Unknowns {
                unknowns: outputs.iter().map(|&index| Unknown { index, dependencies: Some("") }).collect(),
            },
            initial_unknowns: Unknowns {
                unknowns: outputs.iter().map(|&index| Unknown { index, dependencies: None }).collect(),
            },
        },
    }
}

/// The complete modelDescription.xml text.
pub fn xml() -> Result<String, quick_xml::SeError> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    model().serialize(ser)?;
    Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_appears_once_with_its_reference() {
        let x = xml().unwrap();
        for (i, v) in VARIABLES.iter().enumerate() {
            let tag = format!("name=\"{}\" valueReference=\"{i}\"", v.name);
            assert_eq!(x.matches(&tag).count(), 1, "{tag}");
        }
        assert!(x.contains(&format!("guid=\"{GUID}\"")));
    }

    #[test]
    fn model_structure_lists_outputs_by_position() {
        let x = xml().unwrap();
        let n_out = VARIABLES.iter().filter(|v| v.causality == Causality::Output).count();
        assert_eq!(x.matches("dependencies=\"\"").count(), n_out);
        let first = VARIABLES.iter().position(|v| v.name == "nav_lat").unwrap() + 1;
        assert!(x.contains(&format!("<Unknown index=\"{first}\" dependencies=\"\"/>")));
        assert!(x.contains("<Integer start=\"0\" min=\"0\" max=\"3\"/>"));
        assert!(x.contains("<Boolean start=\"false\"/>"));
    }

    #[test]
    fn every_variable_has_its_group_in_the_vendor_annotation() {
        let x = xml().unwrap();
        let (vendor, variables) =
            (x.find("<VendorAnnotations>").unwrap(), x.find("<ModelVariables>").unwrap());
        assert!(x.find("<DefaultExperiment").unwrap() < vendor && vendor < variables, "FMI 2.0 order");
        let tool = &x[vendor..x.find("</VendorAnnotations>").unwrap()];
        assert!(tool.contains("<Tool name=\"gpsins\">") && tool.contains("<Groups>"));
        assert_eq!(tool.matches("<Variable name=").count(), VARIABLES.len());
        assert!(tool.contains("<Variable name=\"imu_dvel_z\" group=\"imu_increments\"/>"), "{tool}");
        // ScalarVariables stay plain: strict importers refuse elements they do not know there.
        assert!(!x[variables..].contains("<Annotations>"));
    }
}
