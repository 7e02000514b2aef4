//! DDS Security for the nodes, configured the way SROS2 configures an rcl node.
//!
//! rcl reads four environment variables and the node's `--enclave` argument:
//!
//! - `ROS_SECURITY_ENABLE`: security is on only when it is exactly `true`;
//! - `ROS_SECURITY_STRATEGY`: `Enforce` makes missing security files an error; anything
//!   else (rcl's default, "Permissive") runs the node unsecured with a warning;
//! - `ROS_SECURITY_KEYSTORE`: the keystore directory (`acf keystore create`);
//! - `ROS_SECURITY_ENCLAVE_OVERRIDE`: the enclave, before `--enclave`, before `/`.
//!
//! An enclave's directory is `KEYSTORE/enclaves/<enclave>` and holds the six files of
//! [`ENCLAVE_FILES`], the names of rmw_dds_common that RustDDS also takes
//! (`DomainParticipantSecurityConfigFiles::with_ros_default_names`). The DDS Security
//! plugins (OMG DDS Security 1.1: authentication PKI-DH, access control, AES-GCM
//! crypto) then admit only participants whose identity the keystore's CA signed, and only
//! the writers and readers their signed permissions allow.

use std::path::{Path, PathBuf};

/// The files of an enclave directory, as rmw_dds_common names them.
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// How a node runs when security is enabled but its files are missing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Refuse to start (`ROS_SECURITY_STRATEGY=Enforce`).
    Enforce,
    /// Run unsecured with a warning (rcl's default).
    Permissive,
}

/// Security settings of one participant, read from the environment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Settings {
    /// `ROS_SECURITY_KEYSTORE`.
    pub keystore: Option<PathBuf>,
    /// The enclave path, e.g. `/acf/rotor_sim`.
    pub enclave: String,
    /// `ROS_SECURITY_STRATEGY`.
    pub strategy: Strategy,
}

/// The directory of an enclave in a keystore.
pub fn enclave_dir(keystore: &Path, enclave: &str) -> PathBuf {
    let mut d = keystore.join("enclaves");
    for part in enclave.split('/').filter(|p| !p.is_empty()) {
        d.push(part);
    }
    d
}

/// The settings from environment values (`get` returns a variable's value), or `None`
/// when `ROS_SECURITY_ENABLE` is not `true`. `enclave_arg` is the node's `--enclave`.
pub fn settings_from(
    get: impl Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
) -> Option<Settings> {
    if get("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
        return None;
    }
    let strategy = if get("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce") {
        Strategy::Enforce
    } else {
        Strategy::Permissive
    };
    let enclave = get("ROS_SECURITY_ENCLAVE_OVERRIDE")
        .filter(|e| !e.is_empty())
        .or_else(|| enclave_arg.map(str::to_string))
        .unwrap_or_else(|| "/".to_string());
    let keystore = get("ROS_SECURITY_KEYSTORE")
        .filter(|k| !k.is_empty())
        .map(PathBuf::from);
    Some(Settings {
        keystore,
        enclave,
        strategy,
    })
}

/// The settings from this process's environment ([`settings_from`]).
pub fn settings(enclave_arg: Option<&str>) -> Option<Settings> {
    settings_from(|k| std::env::var(k).ok(), enclave_arg)
}

/// Turn security on, enforced, with `keystore`, for this process and the processes it
/// starts. Call it before any thread starts (it sets environment variables).
pub fn enable(keystore: &Path) {
    std::env::set_var("ROS_SECURITY_ENABLE", "true");
    std::env::set_var("ROS_SECURITY_STRATEGY", "Enforce");
    std::env::set_var("ROS_SECURITY_KEYSTORE", keystore);
}

/// What is missing for `enclave` in `keystore`, or `None` when its files are all there.
pub fn enclave_missing(keystore: &Path, enclave: &str) -> Option<String> {
    missing(&Settings {
        keystore: Some(keystore.to_path_buf()),
        enclave: enclave.to_string(),
        strategy: Strategy::Enforce,
    })
}

/// What is wrong with an enclave, or `None` when all its files are there.
fn missing(s: &Settings) -> Option<String> {
    let Some(ks) = &s.keystore else {
        return Some("ROS_SECURITY_ENABLE=true but ROS_SECURITY_KEYSTORE is not set".into());
    };
    let dir = enclave_dir(ks, &s.enclave);
    if !dir.is_dir() {
        return Some(format!(
            "enclave {} has no directory {} in the keystore (acf keystore create {} makes \
             the loop's enclaves)",
            s.enclave,
            dir.display(),
            ks.display()
        ));
    }
    let absent: Vec<&str> = ENCLAVE_FILES
        .iter()
        .copied()
        .filter(|f| !dir.join(f).is_file())
        .collect();
    if absent.is_empty() {
        None
    } else {
        Some(format!(
            "enclave {}: {} missing {}",
            s.enclave,
            dir.display(),
            absent.join(", ")
        ))
    }
}

/// The enclave directory to secure a participant with, `None` to run unsecured (security
/// off, or Permissive with files missing: then a warning on stderr), or an error
/// (Enforce with files missing) naming the variable, enclave and file.
pub fn enclave_to_use(s: Option<&Settings>) -> Result<Option<PathBuf>, String> {
    let Some(s) = s else { return Ok(None) };
    match (missing(s), s.strategy) {
        (None, _) => Ok(Some(enclave_dir(
            s.keystore.as_deref().expect("checked by missing"),
            &s.enclave,
        ))),
        (Some(why), Strategy::Enforce) => Err(format!(
            "DDS Security (ROS_SECURITY_STRATEGY=Enforce): {why}"
        )),
        (Some(why), Strategy::Permissive) => {
            eprintln!(
                "acf: warning: DDS Security is enabled but {why}; running unsecured \
                 (set ROS_SECURITY_STRATEGY=Enforce to refuse instead)"
            );
            Ok(None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn security_is_on_only_for_enable_true_as_in_rcl() {
        assert_eq!(settings_from(env(&[]), Some("/acf/x")), None);
        assert_eq!(
            settings_from(env(&[("ROS_SECURITY_ENABLE", "1")]), None),
            None
        );
        let s = settings_from(env(&[("ROS_SECURITY_ENABLE", "true")]), None).unwrap();
        assert_eq!(s.strategy, Strategy::Permissive);
        assert_eq!(s.enclave, "/");
    }

    #[test]
    fn the_override_wins_over_the_enclave_argument() {
        let e = env(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_ENCLAVE_OVERRIDE", "/o"),
            ("ROS_SECURITY_KEYSTORE", "/ks"),
        ]);
        let s = settings_from(e, Some("/acf/rotor_sim")).unwrap();
        assert_eq!(s.enclave, "/o");
        assert_eq!(s.strategy, Strategy::Enforce);
        assert_eq!(
            enclave_dir(Path::new("/ks"), "/acf/rotor_sim"),
            PathBuf::from("/ks/enclaves/acf/rotor_sim")
        );
    }

    #[test]
    fn enforce_names_what_is_missing_permissive_runs_unsecured() {
        let dir = std::env::temp_dir().join(format!("acf_sec_{}", std::process::id()));
        let enc = enclave_dir(&dir, "/acf/n");
        std::fs::create_dir_all(&enc).unwrap();
        for f in &ENCLAVE_FILES[..5] {
            std::fs::write(enc.join(f), "x").unwrap();
        }
        let mut s = Settings {
            keystore: Some(dir.clone()),
            enclave: "/acf/n".into(),
            strategy: Strategy::Enforce,
        };
        let e = enclave_to_use(Some(&s)).unwrap_err();
        assert!(e.contains("permissions.p7s") && e.contains("/acf/n"), "{e}");
        s.strategy = Strategy::Permissive;
        assert_eq!(enclave_to_use(Some(&s)).unwrap(), None);
        std::fs::write(enc.join("permissions.p7s"), "x").unwrap();
        assert_eq!(enclave_to_use(Some(&s)).unwrap(), Some(enc));
        s.keystore = None;
        s.strategy = Strategy::Enforce;
        assert!(enclave_to_use(Some(&s))
            .unwrap_err()
            .contains("ROS_SECURITY_KEYSTORE"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
