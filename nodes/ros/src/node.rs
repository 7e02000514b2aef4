//! One ROS 2 node of the loop: arguments, parameters, publishers and subscriptions.

use crate::topics::TopicSpec;
use acf_common::{
    collect_entries, resolve, resolve_topic, Constraint, ParamDecl, ParamErrors, ParamValue,
    ParamsFile, Resolved, RosArgs,
};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::log::LogLevel;
use ros2_client::parameters::{NumericRange, ParameterDescriptor, ParameterType};
use ros2_client::rosout::RosoutRaw;
use ros2_client::{
    Context, MessageTypeName, Name, Node, NodeName, NodeOptions, ParameterValue, Publisher,
    Subscription,
};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Mutex;

/// A node's arguments and parameters, resolved before any middleware starts, so bad
/// input is reported with file, line and key and nothing is half-created.
#[derive(Debug)]
pub struct NodeSetup {
    /// The parsed `--ros-args`.
    pub args: RosArgs,
    /// Node name (after `-r __node:=`).
    pub name: String,
    /// Namespace (after `-r __ns:=`), "/" by default.
    pub namespace: String,
    /// Fully qualified name.
    pub fqn: String,
    /// Resolved parameters.
    pub params: Resolved,
}

/// A live parameter change accepted by the node's parameter services.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamChange {
    /// Dotted name.
    pub name: String,
    /// New value (declared type, constraints checked).
    pub value: ParamValue,
}

impl NodeSetup {
    /// From this process's command line.
    pub fn from_env(default_name: &str, decls: &[ParamDecl]) -> Result<NodeSetup, String> {
        let args: Vec<String> = std::env::args().skip(1).collect();
        Self::from_args(&args, default_name, decls)
    }

    /// From arguments (without argv[0]).
    pub fn from_args(
        argv: &[String],
        default_name: &str,
        decls: &[ParamDecl],
    ) -> Result<NodeSetup, String> {
        let args = RosArgs::parse(argv).map_err(|e| e.to_string())?;
        let name = args.effective_node_name(default_name);
        let namespace = args.effective_namespace(default_name, "/");
        let fqn = acf_common::fully_qualified_name(&namespace, &name);
        let mut files = Vec::new();
        for f in &args.params_files {
            files.push(ParamsFile::load(f).map_err(|e| e.to_string())?);
        }
        let entries = collect_entries(&files, &args.overrides, &fqn);
        let params = resolve(decls, &entries, &name).map_err(|ParamErrors(es)| {
            es.iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        })?;
        Ok(NodeSetup {
            args,
            name,
            namespace,
            fqn,
            params,
        })
    }

    /// The resolved absolute name of a topic of the contract.
    pub fn topic(&self, spec: &TopicSpec) -> String {
        resolve_topic(spec.name, &self.namespace, &self.name, &self.args.remaps)
    }
}

fn to_ros(v: &ParamValue) -> ParameterValue {
    match v {
        ParamValue::Bool(b) => ParameterValue::Boolean(*b),
        ParamValue::Integer(i) => ParameterValue::Integer(*i),
        ParamValue::Double(d) => ParameterValue::Double(*d),
        ParamValue::String(s) => ParameterValue::String(s.clone()),
        ParamValue::BoolArray(a) => ParameterValue::BooleanArray(a.clone()),
        ParamValue::IntegerArray(a) => ParameterValue::IntegerArray(a.clone()),
        ParamValue::DoubleArray(a) => ParameterValue::DoubleArray(a.clone()),
        ParamValue::StringArray(a) => ParameterValue::StringArray(a.clone()),
    }
}

fn from_ros(v: &ParameterValue) -> Option<ParamValue> {
    Some(match v {
        ParameterValue::Boolean(b) => ParamValue::Bool(*b),
        ParameterValue::Integer(i) => ParamValue::Integer(*i),
        ParameterValue::Double(d) => ParamValue::Double(*d),
        ParameterValue::String(s) => ParamValue::String(s.clone()),
        ParameterValue::BooleanArray(a) => ParamValue::BoolArray(a.clone()),
        ParameterValue::IntegerArray(a) => ParamValue::IntegerArray(a.clone()),
        ParameterValue::DoubleArray(a) => ParamValue::DoubleArray(a.clone()),
        ParameterValue::StringArray(a) => ParamValue::StringArray(a.clone()),
        _ => return None,
    })
}

/// A running node: the ros2-client node, its spinner thread, and the live parameter
/// changes it accepted.
pub struct NodeHandle {
    /// The ros2-client node.
    pub node: Node,
    /// Accepted live parameter changes, applied by the node at revolution boundaries.
    pub changes: Receiver<ParamChange>,
    _context: Context,
    spinning: bool,
}

/// Largest domain id ROS 2 accepts: above it the RTPS port numbers (7400 + 250 d + ...)
/// leave the 16-bit port range.
pub const MAX_DOMAIN_ID: u16 = 232;

/// The DDS domain of a ROS_DOMAIN_ID value: unset or empty is domain 0, as in ROS 2;
/// anything but an integer 0..=232 is an error naming the value (a typo must not
/// silently join domain 0 and another loop there).
pub fn parse_domain_id(value: Option<&str>) -> Result<u16, String> {
    let Some(v) = value.map(str::trim).filter(|v| !v.is_empty()) else {
        return Ok(0);
    };
    match v.parse::<u16>() {
        Ok(d) if d <= MAX_DOMAIN_ID => Ok(d),
        _ => Err(format!(
            "ROS_DOMAIN_ID={v:?} is not a DDS domain id (an integer from 0 to {MAX_DOMAIN_ID})"
        )),
    }
}

/// The DDS domain from the ROS_DOMAIN_ID environment variable ([`parse_domain_id`]).
pub fn domain_id() -> Result<u16, String> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) => parse_domain_id(Some(&v)),
        Err(std::env::VarError::NotPresent) => Ok(0),
        Err(std::env::VarError::NotUnicode(v)) => Err(format!(
            "ROS_DOMAIN_ID={v:?} is not a DDS domain id (an integer from 0 to {MAX_DOMAIN_ID})"
        )),
    }
}

/// A DDS context; inside the private namespace (or with ACF_LOOPBACK_ONLY set) bound
/// to loopback only; secured with the enclave of ROS_SECURITY_ENCLAVE_OVERRIDE when
/// ROS_SECURITY_ENABLE is true ([`crate::security`]).
pub fn context() -> Result<Context, String> {
    context_in(None)
}

/// [`context`] for a participant whose own enclave is `enclave` (a node's `--enclave`,
/// or the launcher's), which ROS_SECURITY_ENCLAVE_OVERRIDE still overrides.
pub fn context_in(enclave: Option<&str>) -> Result<Context, String> {
    crate::dds_log::init();
    let mut b = DomainParticipantBuilder::new(domain_id()?);
    if crate::netns::inside() || std::env::var_os("ACF_LOOPBACK_ONLY").is_some() {
        b = b.with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])]);
    }
    let settings = crate::security::settings(enclave);
    let secured = crate::security::enclave_to_use(settings.as_ref())?;
    if let Some(dir) = &secured {
        // SROS2 keys are not password-protected (RustDDS cannot read encrypted ones).
        b = b.builtin_security(
            ros2_client::dds::rustdds::DomainParticipantSecurityConfigFiles::with_ros_default_names(
                dir,
                String::new(),
            ),
        );
    }
    let dp = b.build().map_err(|e| match &secured {
        Some(dir) => format!(
            "cannot create the secured DDS participant (enclave {}): {e}",
            dir.display()
        ),
        None => format!("cannot create the DDS participant: {e}"),
    })?;
    Context::from_domain_participant(dp)
        .map_err(|e| format!("cannot create the ROS 2 context: {e:?}"))
}

/// The GUID prefix of a context's DDS participant, shared by all its writers.
pub fn participant(context: &Context) -> crate::trust::Prefix {
    use ros2_client::dds::rustdds::RTPSEntity;
    let b = context.domain_participant().guid().to_bytes();
    let mut p = [0u8; 12];
    p.copy_from_slice(&b[..12]);
    p
}

/// Whether `name` may change while the node runs: listed in `live`, or under a listed
/// dotted prefix ending in '.'.
fn is_live(live: &[String], name: &str) -> bool {
    live.iter()
        .any(|l| l == name || (l.ends_with('.') && name.starts_with(l.as_str())))
}

/// The `rcl_interfaces/msg/ParameterDescriptor` of a declaration, as `ros2 param
/// describe` shows it: the description `acf params show` prints, the numeric range (a
/// double or integer range; step 0, i.e. any value in it), the other constraints as
/// `additional_constraints`, and read-only unless the parameter may change while the
/// node runs (the validator refuses those sets with the same reason).
pub fn descriptor(decl: &ParamDecl, live: bool) -> ParameterDescriptor {
    let mut range = NumericRange::NotSpecified;
    let mut others = Vec::new();
    for c in &decl.constraints {
        match (c, &range) {
            (Constraint::DoubleRange { min, max }, NumericRange::NotSpecified) => {
                range = NumericRange::FloatingPointRange {
                    from_value: *min,
                    to_value: *max,
                    step: 0.0,
                }
            }
            (Constraint::IntegerRange { min, max }, NumericRange::NotSpecified) => {
                range = NumericRange::IntegerRange {
                    from_value: *min,
                    to_value: *max,
                    step: 0,
                }
            }
            _ => others.push(c.to_string()),
        }
    }
    let read_only = decl.read_only || !live;
    if read_only {
        others.push(
            "read at start-up only (params file or -p); restart the node to change it".into(),
        );
    }
    ParameterDescriptor {
        name: decl.name.clone(),
        param_type: ParameterType::NotSet, // the store puts the value's type here
        description: decl.description.clone(),
        additional_constraints: others.join("; "),
        read_only,
        dynamic_typing: false,
        range,
    }
}

/// `use_sim_time`, which ros2-client declares on every node.
fn use_sim_time_descriptor() -> ParameterDescriptor {
    ParameterDescriptor {
        name: "use_sim_time".into(),
        param_type: ParameterType::Bool,
        description: "true: this node's /rosout lines are stamped with the last /clock \
                      (rotor_sim's simulation time) instead of wall time; the topics' \
                      headers carry the simulation's time either way"
            .into(),
        additional_constraints: String::new(),
        read_only: false,
        dynamic_typing: false,
        range: NumericRange::NotSpecified,
    }
}

impl NodeHandle {
    /// Create the node with every declared parameter, the six parameter services, and
    /// /rosout. `live` names the parameters (or dotted prefixes ending in '.') that may
    /// change while running; others are refused with a reason.
    pub fn new(setup: &NodeSetup, live: &[&str]) -> Result<NodeHandle, String> {
        let context = context_in(setup.args.enclave.as_deref())?;
        // `acf run` reads this line from the node's log to tell the other nodes whom
        // to take their inputs from (crate::trust).
        eprintln!(
            "{}{}",
            crate::trust::PARTICIPANT_LINE,
            crate::trust::hex(&participant(&context))
        );
        let mut opts = NodeOptions::new()
            .enable_rosout(true)
            .start_parameter_services(true);
        let live: Vec<String> = live.iter().map(|s| s.to_string()).collect();
        for p in setup.params.iter() {
            opts = opts
                .declare_parameter(&p.decl.name, to_ros(&p.value))
                .parameter_descriptor(descriptor(&p.decl, is_live(&live, &p.decl.name)));
        }
        opts = opts.parameter_descriptor(use_sim_time_descriptor());
        let decls: Vec<ParamDecl> = setup.params.iter().map(|p| p.decl.clone()).collect();
        let (tx, rx): (Sender<ParamChange>, Receiver<ParamChange>) = channel();
        let tx = Mutex::new(tx);
        let validator_decls = decls.clone();
        // The validator also sees the declarations at creation; only later sets are live.
        let running = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let running_v = running.clone();
        let running_a = running.clone();
        opts = opts.parameter_validator(Box::new(move |name, value| {
            let Some(d) = validator_decls.iter().find(|d| d.name == name) else {
                return Err(format!("unknown parameter '{name}'"));
            };
            if !running_v.load(std::sync::atomic::Ordering::SeqCst) {
                return Ok(());
            }
            if !is_live(&live, name) {
                return Err(format!(
                    "'{name}' is read at start-up only; restart the node to change it"
                ));
            }
            let v = from_ros(value).ok_or_else(|| format!("'{name}': unsupported value type"))?;
            d.accept(&v)
                .map(|_| ())
                .map_err(|e| format!("'{name}': {e}"))
        }));
        let action_decls = decls;
        opts = opts.parameter_set_action(Box::new(move |name, value| {
            if !running_a.load(std::sync::atomic::Ordering::SeqCst) {
                return Ok(());
            }
            let v = from_ros(value).ok_or_else(|| format!("'{name}': unsupported value type"))?;
            let d = action_decls
                .iter()
                .find(|d| d.name == name)
                .ok_or_else(|| format!("unknown parameter '{name}'"))?;
            let v = d.accept(&v).map_err(|e| format!("'{name}': {e}"))?;
            if let Ok(tx) = tx.lock() {
                let _ = tx.send(ParamChange {
                    name: name.to_string(),
                    value: v,
                });
            }
            Ok(())
        }));
        let node_name = NodeName::new(&setup.namespace, &setup.name)
            .map_err(|e| format!("bad node name {}: {e:?}", setup.fqn))?;
        let node = context
            .new_node(node_name, opts)
            .map_err(|e| format!("cannot create node {}: {e:?}", setup.fqn))?;
        running.store(true, std::sync::atomic::Ordering::SeqCst);
        Ok(NodeHandle {
            node,
            changes: rx,
            _context: context,
            spinning: false,
        })
    }

    /// A publisher on a topic of the contract (name already resolved).
    pub fn publisher<T: Serialize>(
        &mut self,
        topic: &str,
        spec: &TopicSpec,
    ) -> Result<Publisher<T>, String> {
        publisher(&mut self.node, topic, spec)
    }

    /// A subscription on a topic of the contract (name already resolved).
    pub fn subscription<T: DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        spec: &TopicSpec,
    ) -> Result<Subscription<T>, String> {
        subscription(&mut self.node, topic, spec)
    }

    /// Start the spinner (parameter services, graph, discovery) on its own thread.
    pub fn spin(&mut self) -> Result<(), String> {
        if self.spinning {
            return Ok(());
        }
        let spinner = self
            .node
            .spinner()
            .map_err(|e| format!("cannot start the spinner: {e:?}"))?;
        std::thread::Builder::new()
            .name("ros-spinner".into())
            .spawn(move || {
                let _ = futures::executor::block_on(spinner.spin());
            })
            .map_err(|e| format!("cannot start the spinner thread: {e}"))?;
        self.spinning = true;
        Ok(())
    }

    /// Log to /rosout and stderr.
    pub fn log(&self, level: LogLevel, msg: &str) {
        let tag = match level {
            LogLevel::Fatal => "FATAL",
            LogLevel::Error => "ERROR",
            LogLevel::Warn => "WARN",
            LogLevel::Info => "INFO",
            LogLevel::Debug => "DEBUG",
        };
        eprintln!("[{tag}] [{}]: {msg}", self.node.fully_qualified_name());
        // Wall time, or the last /clock with use_sim_time (what rclcpp's logger does).
        self.node.rosout_raw(
            ros2_client::builtin_interfaces::Time::from(self.node.time_now()),
            level,
            self.node.base_name(),
            msg,
            file!(),
            "acf_ros::NodeHandle::log",
            line!(),
        );
    }
}

/// The ros2-client name of an absolute topic name ("/rig2/rotor/revolution").
pub fn ros_name(full: &str) -> Result<Name, String> {
    let (ns, base) = full.rsplit_once('/').unwrap_or(("", full));
    let ns = if ns.is_empty() { "/" } else { ns };
    Name::new(ns, base).map_err(|e| format!("bad topic name {full}: {e:?}"))
}

fn topic(
    node: &mut Node,
    full: &str,
    spec: &TopicSpec,
) -> Result<ros2_client::dds::rustdds::Topic, String> {
    node.create_topic(
        &ros_name(full)?,
        MessageTypeName::new(spec.package, spec.type_name),
        &spec.qos(),
    )
    .map_err(|e| format!("cannot create topic {full}: {e:?}"))
}

/// A publisher of `node` on the absolute topic `full` with the contract's type and QoS.
pub fn publisher<T: Serialize>(
    node: &mut Node,
    full: &str,
    spec: &TopicSpec,
) -> Result<Publisher<T>, String> {
    let t = topic(node, full, spec)?;
    node.create_publisher(&t, None)
        .map_err(|e| format!("cannot publish {full}: {e:?}"))
}

/// A subscription of `node` on the absolute topic `full` with the contract's type and QoS.
pub fn subscription<T: DeserializeOwned + 'static>(
    node: &mut Node,
    full: &str,
    spec: &TopicSpec,
) -> Result<Subscription<T>, String> {
    let t = topic(node, full, spec)?;
    node.create_subscription(&t, None)
        .map_err(|e| format!("cannot subscribe {full}: {e:?}"))
}

#[cfg(test)]
mod tests {

    #[test]
    fn descriptor_carries_description_range_and_read_only() {
        let d = ParamDecl::double("weights.u", 1e-9, "W_u, weight on the flap amplitudes")
            .range(0.0, 1.0);
        let live = descriptor(&d, true);
        assert_eq!(live.description, "W_u, weight on the flap amplitudes");
        assert!(!live.read_only);
        assert!(matches!(
            live.range,
            NumericRange::FloatingPointRange { from_value, to_value, step }
                if from_value == 0.0 && to_value == 1.0 && step == 0.0
        ));
        assert!(live.additional_constraints.is_empty());
        let fixed = descriptor(&d, false);
        assert!(fixed.read_only);
        assert!(fixed.additional_constraints.contains("start-up only"));

        let n = ParamDecl::integer("rotor.blades", 4, "n_b")
            .int_range(2, 8)
            .read_only();
        let dn = descriptor(&n, true);
        assert!(dn.read_only, "a read-only declaration stays read-only");
        assert!(matches!(
            dn.range,
            NumericRange::IntegerRange {
                from_value: 2,
                to_value: 8,
                step: 0
            }
        ));
        let s = ParamDecl::string("aero.model", "quasisteady", "aerodynamics")
            .one_of(&["quasisteady", "rfa"]);
        let ds = descriptor(&s, false);
        assert!(matches!(ds.range, NumericRange::NotSpecified));
        assert!(ds
            .additional_constraints
            .starts_with("one of [\"quasisteady\", \"rfa\"]"));
    }

    use super::*;

    #[test]
    fn domain_ids_of_ros_2_are_taken_others_refused() {
        assert_eq!(parse_domain_id(None), Ok(0));
        assert_eq!(parse_domain_id(Some("")), Ok(0));
        assert_eq!(parse_domain_id(Some(" 7 ")), Ok(7));
        assert_eq!(parse_domain_id(Some("232")), Ok(232));
        for bad in ["abc", "-1", "233", "300", "1.5", "65536"] {
            let e = parse_domain_id(Some(bad)).unwrap_err();
            assert!(e.contains("ROS_DOMAIN_ID") && e.contains(bad), "{e}");
        }
    }
}
