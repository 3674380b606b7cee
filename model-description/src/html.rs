//! `documentation/index.html`: the interface as a readable page.

use crate::table::{display_unit_factor, format_real, unit_definitions, Start, Variable};
use crate::{
    guid, variables, FmiVersion, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, INDEPENDENT_NAME,
    INDEPENDENT_VR, LOG_CATEGORIES, MODEL_IDENTIFIER,
};
use std::fmt::Write;

/// Escapes text for HTML element content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A start value in the display unit, e.g. `37 deg` (empty if there is no display unit).
fn display_value(v: &Variable, x: f64) -> String {
    match (v.unit, v.display_unit) {
        (Some(u), Some(d)) => match display_unit_factor(u, d) {
            Some(f) => format!("{} {d}", format_display(f * x)),
            None => String::new(),
        },
        _ => String::new(),
    }
}

/// A display value rounded to 12 significant digits (the XML keeps the exact SI value).
fn format_display(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let s = format!("{x:.12e}");
    let v: f64 = s.parse().unwrap_or(x);
    format_real(v)
}

const SEMANTICS: &str = r#"
<h2>Semantics</h2>
<ul>
<li><b>Inputs are held</b> (zero-order hold) over each communication step: the IMU sample
(<code>imu.gyro_*</code> = &omega;<sub>ib</sub><sup>b</sup> in rad/s, <code>imu.accel_*</code> =
f<sup>b</sup> in m/s&sup2;, body x forward, y starboard, z down) and the log reading
(<code>log.speed</code>, forward speed through the water, m/s; used only while
<code>log.valid</code> is true). An input is checked when it is set, against the current
<code>imu.max_gyro</code>/<code>imu.max_accel</code> (set those parameters first when raising
them), and the held inputs are checked again when initialization ends.</li>
<li><b>Position fixes</b> (surface GNSS, USBL): <code>fix.latitude</code>,
<code>fix.longitude</code> (rad), <code>fix.sigma</code> (m, 1&sigma; per horizontal axis) and
<code>fix.valid</code>. A fix is applied <b>once</b>: at the end of the first
<code>fmi2DoStep</code> in which <code>fix.valid</code> is true with values different from the
last fix applied; its time of validity is taken as the end of that step. A host that holds a
10 s USBL fix over many steps therefore applies it once, and a host that sets a new 1 Hz GNSS
fix applies each. The fix is gated by <code>fix.gate</code>: a refused fix is not an error, it
is counted once in <code>kf.fix_rejected</code> and sets <code>kf.status</code> to 5. The fix's
values are checked when set (finite, |latitude| &le; 89.5&deg;, |longitude| &le; &pi;,
0 &lt; &sigma; &le; 1e5 m).</li>
<li><b><code>fmi2DoStep(t<sub>c</sub>, h)</code></b> integrates the strapdown mechanization from
t<sub>c</sub> to t<sub>c</sub>+h in sub-steps of at most <code>imu.max_step</code>, propagates the
error covariance on its grid and runs the Kalman update with the log at every scheduled time
(every <code>kf.period</code> from the start) that falls in the step. Any step size
0 &lt; h &le; 3600 s (one hour; a longer step is refused as a likely unit error) works
(<code>canHandleVariableCommunicationStepSize</code>): the sub-steps always end on the filter's
grid, so h = 0.02 s and h = 0.1 s with the same held inputs are the same filter fed a coarser
input sampling, not a different filter. The inputs are held over the whole step, so the step
should be the IMU's sample period: a step longer than 0.1 s while the IMU inputs change gives
<code>fmi2Warning</code> with a logged message (once per instance). Outputs change only in
<code>fmi2DoStep</code> (no direct feedthrough).</li>
<li><b>With fmpy</b>: <code>simulate_fmu(path, start_time=0, stop_time=T,
output_interval=dt, start_values={...}, input=table, output=[...])</code> with
<code>dt</code> the IMU period. For Co-Simulation fmpy ignores <code>step_size</code>: its
communication step is <code>output_interval</code>, by default the DefaultExperiment's step
doubled until the run has at most 1000 steps (1.28 s for a 1200 s run). Build the input table
with an aligned dtype, <code>np.dtype([("time", np.float64), ("imu.gyro_x", np.float64), ...,
("log.valid", np.bool_)], align=True)</code>: a Boolean field in a packed dtype leaves the
later fields unaligned, which makes fmpy's input lookup much slower. An unconnected log is no
log: <code>log.valid</code> starts false.</li>
<li><b>Parameters</b> may be set after <code>fmi2Instantiate</code> and in
Initialization Mode; <code>fmi2ExitInitializationMode</code> checks every parameter against
its range (the error names the parameter; the FMU stays in Initialization Mode so that the
value can be corrected) and builds the filter. The <b>tunable</b> parameters (the noise
densities <code>noise.*</code> and the gate <code>kf.gate</code>, which a sea state changes)
may also be set between steps: the value is checked at once (a refused value changes
nothing) and used from the next covariance propagation (process noise) or the next update
(log noise, gate). The other parameters are fixed. <code>kf.max_rejections</code> is an
Integer parameter. Outputs read in Initialization Mode are the
solution of the filter built from the current parameters. <code>init.*</code> is the INS's
initial solution, including the misalignment the filter is to remove.</li>
<li><b>A bad sample does not end the run</b> (<code>input.policy</code> = 0, the default): a
non-finite or implausible IMU value (beyond <code>imu.max_gyro</code>,
<code>imu.max_accel</code>) is replaced in the step by the same input of the last accepted
sample (before any, by its start value), a non-finite or implausible <code>log.speed</code>
while <code>log.valid</code> makes the step treat the log as invalid; the step returns
<code>fmi2Warning</code> with a logged message naming the input, the step counts in
<code>kf.bad_inputs</code> and sets <code>kf.status</code> to 8. A NaN <code>log.speed</code>
while <code>log.valid</code> is false is no reading. With <code>input.policy</code> = 1
(strict) such an input is refused as below.</li>
<li><b>Bad input is refused and changes nothing</b>: under <code>input.policy</code> = 1 a
non-finite input or a gyro or accelerometer sample beyond the plausible range; always a
position fix value outside its range, a non-finite parameter value, h &le; 0, a <code>currentCommunicationPoint</code> other than the
FMU's time, a step past a defined stop time, an unknown value reference or a fixed parameter set
after initialization each return <code>fmi2Error</code> with a message (category
<code>logStatusError</code>) naming the function and the variable; the instance is left
exactly as before the call and may be used on.</li>
<li><b>Status queries</b>: <code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the
time, <code>fmi2GetBooleanStatus(fmi2Terminated)</code> false; other kinds return
<code>fmi2Discard</code>. Directional derivatives, input derivatives and
<code>fmi2CancelStep</code> are not supported (<code>fmi2Error</code>).</li>
</ul>
<h2>State</h2>
<p><code>fmi2GetFMUstate</code>/<code>fmi2SetFMUstate</code> save and restore the complete
instance state (FMI state, time, start and stop time, held inputs, the last position fix
applied, parameters and the filter:
navigation solution, estimates, covariance, schedule and counters); a restored run continues
bit-identically. <code>fmi2SerializeFMUstate</code> writes it as a self-checking byte string:
magic <code>EMLIFMU\0</code>, a format version, this FMU's GUID, the instance fields, the
filter's own serialisation and a checksum. <code>fmi2DeSerializeFMUstate</code> rejects a
truncated, corrupted or foreign (other GUID) byte string with <code>fmi2Error</code> and leaves
the instance untouched. <code>fmi2Reset</code> returns to the freshly instantiated state.
Instances are independent (no global mutable state): several may run in one process, from
different threads.</p>
"#;

/// The FMI 2.0 paragraph on status queries, and what the FMI 3.0 page says instead.
const STATUS_2: &str = "<li><b>Status queries</b>";
const STATUS_3: &str = "<li><b>No events, no intermediate update</b>: <code>fmi3DoStep</code> \
returns <code>eventHandlingNeeded</code>, <code>terminateSimulation</code> and \
<code>earlyReturn</code> false and <code>lastSuccessfulTime</code> the new time; the FMU has no \
Event Mode (<code>hasEventMode=false</code>: the Kalman updates happen inside the step on the \
filter's own grid) and no intermediate update (a step is one transaction). The independent \
variable <code>time</code> (value reference 3000) reads the current communication point. \
Directional and adjoint derivatives, output derivatives, clocks, Configuration Mode and the \
Model Exchange and Scheduled Execution functions are not supported (<code>fmi3Error</code>).</li>\n";

/// The FMI 3.0 names of what the FMI 2.0 page mentions (applied in order; then every other
/// `fmi2` prefix becomes `fmi3`).
const FMI3_NAMES: &[(&str, &str)] = &[
    ("FMI 2.0 Co-Simulation", "FMI 3.0 Co-Simulation"),
    ("fmi2Instantiate", "fmi3InstantiateCoSimulation"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    (
        "this FMU's GUID",
        "this FMU's instantiation token (the FMI 2.0 FMU's GUID)",
    ),
    ("other GUID", "other token"),
    ("<p>GUID <code>", "<p>instantiationToken <code>"),
];

/// The documentation page of the FMI 2.0 FMU ([`documentation_html_for`]).
pub fn documentation_html() -> String {
    documentation_html_for(FmiVersion::V2)
}

/// The documentation page of the FMU of `version`: semantics, state, and a table of every
/// variable with its causality, type, unit, display unit, start value and description. The
/// FMI 3.0 page is the FMI 2.0 one with the FMI 3.0 function names, its paragraph on events,
/// and the independent variable `time`.
pub fn documentation_html_for(version: FmiVersion) -> String {
    let page = documentation_html_2();
    match version {
        FmiVersion::V2 => page,
        FmiVersion::V3 => {
            let mut p = page;
            if let Some(a) = p.find(STATUS_2) {
                let b = a + p[a..].find("</li>\n").expect("the paragraph ends") + "</li>\n".len();
                p.replace_range(a..b, STATUS_3);
            }
            for (from, to) in FMI3_NAMES {
                p = p.replace(from, to);
            }
            p = p.replace("fmi2", "fmi3");
            let time_row = format!(
                "<tr><td>0</td><td><code>{INDEPENDENT_NAME}</code></td><td>{INDEPENDENT_VR}</td>\
                 <td>independent</td><td>continuous</td><td>Float64</td><td>s</td><td></td>\
                 <td></td><td></td><td>simulation time: the current communication point (FMI \
                 3.0 only; read only)</td></tr>\n"
            );
            if let Some(a) = p.find("<h2>Variables</h2>") {
                let row_end = a + p[a..].find("</tr>\n").expect("header row") + "</tr>\n".len();
                p.insert_str(row_end, &time_row);
            }
            for t in ["Real", "Integer"] {
                p = p.replace(
                    &format!("<td>{t}</td>"),
                    &format!("<td>{}</td>", fmi3_type(t)),
                );
            }
            p
        }
    }
}

fn fmi3_type(t: &str) -> &'static str {
    match t {
        "Real" => "Float64",
        _ => "Int32",
    }
}

fn documentation_html_2() -> String {
    let vars = variables();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{id} FMU</title>\n<style>\n\
         body {{ font-family: sans-serif; max-width: 80em; margin: 2em auto; line-height: 1.4; }}\n\
         table {{ border-collapse: collapse; font-size: 90%; }}\n\
         th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}\n\
         th {{ background: #eee; }}\n\
         code {{ white-space: nowrap; }}\n\
         </style>\n</head>\n<body>\n<h1>{id}: E.M.-log-aided strapdown INS (FMI 2.0 Co-Simulation)</h1>\n\
         <p>The emlog-ins navigation filter: a strapdown INS aided by an electromagnetic speed \
         log (forward speed through the water), with the 15-state indirect-feedback Kalman \
         filter of Yu &amp; Jeon for in-motion alignment of an underwater vehicle, extended \
         by the horizontal position errors (17 states). \
         It estimates the attitude misalignment, the gyro and accelerometer biases, the log's \
         scale factor and bias and the sea current.</p>\n\
         <p>GUID <code>{guid}</code>. Default experiment: 0 to {stop} s, step {step} s. \
         All values are SI (m, s, rad); angles are displayed in deg, gyro biases in deg/h and angular rates in deg/s.</p>\n",
        id = MODEL_IDENTIFIER,
        guid = esc(guid()),
        stop = format_real(DEFAULT_STOP_TIME),
        step = format_real(DEFAULT_STEP_SIZE),
    );
    h.push_str(SEMANTICS);

    h.push_str(
        "<h2>Variables</h2>\n<table>\n<tr><th>#</th><th>name</th><th>value reference</th>\
         <th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th>\
         <th>start</th><th>range</th><th>description</th></tr>\n",
    );
    for (i, v) in vars.iter().enumerate() {
        let start = match v.start {
            None => "(calculated)".to_owned(),
            Some(Start::Real(x)) => {
                let d = display_value(v, x);
                if d.is_empty() {
                    format_real(x)
                } else {
                    format!("{} ({d})", format_real(x))
                }
            }
            Some(s) => s.xml_value(),
        };
        let range = match (v.min, v.max) {
            (Some(a), Some(b)) => format!("[{}, {}]", format_real(a), format_real(b)),
            _ => String::new(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            i + 1,
            esc(v.name),
            v.value_reference,
            v.causality.xml_name(),
            v.variability.xml_name(),
            v.var_type.xml_name(),
            esc(v.unit.unwrap_or("")),
            esc(v.display_unit.unwrap_or("")),
            esc(&start),
            esc(&range),
            esc(v.description),
        );
    }
    h.push_str("</table>\n");

    h.push_str(
        "<h2>Units</h2>\n<p>Display value = factor &times; value. The noise densities \
         (m/s&sup2;/&radic;Hz = m&middot;s<sup>-1.5</sup>, rad/s/&radic;Hz = \
         rad&middot;s<sup>-0.5</sup>) have no base unit: FMI's base-unit exponents are \
         integers. They have the display units of data sheets: &micro;g/&radic;Hz \
         (<code>ug/sqrt(Hz)</code>, g = 9.80665 m/s&sup2;) for the accelerometer, angle \
         random walk in &deg;/&radic;h (<code>deg/sqrt(h)</code>) and &deg;/h/&radic;Hz for the \
         gyro.</p>\n<table>\n<tr><th>unit</th><th>base unit</th><th>display units</th></tr>\n",
    );
    for u in unit_definitions(vars) {
        let base = match u.base {
            None => "(none)".to_owned(),
            Some(b) => {
                let mut parts = Vec::new();
                for (n, e) in [("m", b.m), ("s", b.s), ("rad", b.rad)] {
                    match e {
                        0 => {}
                        1 => parts.push(n.to_owned()),
                        e => parts.push(format!("{n}^{e}")),
                    }
                }
                if parts.is_empty() {
                    "1 (dimensionless)".to_owned()
                } else {
                    parts.join("&middot;")
                }
            }
        };
        let displays = u
            .display_units
            .iter()
            .map(|d| format!("{} (factor {})", esc(d.name), format_real(d.factor)))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td></tr>",
            esc(u.name),
            base,
            displays
        );
    }
    h.push_str("</table>\n");

    h.push_str(
        "<h2>Log categories</h2>\n<p>Messages go to the host's logger only. Errors are always \
         logged; other categories when enabled with <code>fmi2SetDebugLogging</code> (or \
         <code>loggingOn</code> at instantiation; no categories listed = all).</p>\n<table>\n\
         <tr><th>category</th><th>description</th></tr>\n",
    );
    for c in LOG_CATEGORIES {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            esc(c.name),
            esc(c.description)
        );
    }
    h.push_str("</table>\n</body>\n</html>\n");
    h
}
