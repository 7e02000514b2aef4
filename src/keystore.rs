//! `acf keystore create`: an SROS2-layout keystore for the loop's DDS Security.
//!
//! One certificate authority (EC P-256, as `ros2 security create_keystore`) is both the
//! identity CA and the permissions CA. It signs:
//!
//! - the domain governance (OMG DDS Security 1.1, section 9.4.1.2): no unauthenticated
//!   participants, join access control, discovery and liveliness encrypted, RTPS
//!   messages signed, every topic read- and write-access-controlled and encrypted;
//! - per enclave (section 9.4.1.3), an identity certificate with subject `CN=<enclave>`
//!   and a permissions document that lets the enclave subscribe to everything and
//!   publish everything but the loop topics of the other nodes.
//!
//! So only `/acf/acf_controller` may write `acf/flap_command`, only `/acf/hub_analyzer`
//! `rotor/hub_harmonics`, and only `/acf/rotor_sim` `rotor/revolution` (and the rest of
//! the simulator's topics). `/acf/recorder` (the launcher's recorder) and
//! `/acf/observer` (a plotting tool or an rclpy peer) may read but write none of them.
//!
//! Layout (as sros2 writes it, with copies where sros2 makes symlinks):
//! `public/{ca,identity_ca,permissions_ca}.cert.pem`, `private/ca.key.pem`,
//! `enclaves/governance.{xml,p7s}`, `enclaves/<enclave>/` with the six files of
//! [`acf_ros::security::ENCLAVE_FILES`] and `permissions.xml`.

use acf_ros::security::enclave_dir;
use openssl::asn1::{Asn1Integer, Asn1Time};
use openssl::bn::BigNum;
use openssl::ec::{EcGroup, EcKey};
use openssl::hash::MessageDigest;
use openssl::nid::Nid;
use openssl::pkcs7::{Pkcs7, Pkcs7Flags};
use openssl::pkey::{PKey, Private};
use openssl::stack::Stack;
use openssl::x509::extension::{BasicConstraints, KeyUsage};
use openssl::x509::{X509Builder, X509NameBuilder, X509};
use std::path::Path;

/// A loop topic (DDS name pattern, "rt/" + the ROS name, any namespace) and the only
/// enclave that may publish it.
pub const WRITERS: [(&str, &str); 10] = [
    ("rt/*rotor/revolution", "/acf/rotor_sim"),
    ("rt/*rotor/telemetry", "/acf/rotor_sim"),
    ("rt/*rotor/trim", "/acf/rotor_sim"),
    ("rt/*rotor/state", "/acf/rotor_sim"),
    ("rt/*rotor/hub_wrench", "/acf/rotor_sim"),
    ("rt/clock", "/acf/rotor_sim"),
    ("rt/tf", "/acf/rotor_sim"),
    ("rt/*rotor/hub_harmonics", "/acf/hub_analyzer"),
    ("rt/*acf/flap_command", "/acf/acf_controller"),
    ("rt/*acf/status", "/acf/acf_controller"),
];

/// The enclaves of a loop keystore.
pub const ENCLAVES: [&str; 5] = [
    "/acf/rotor_sim",
    "/acf/hub_analyzer",
    "/acf/acf_controller",
    "/acf/recorder",
    "/acf/observer",
];

/// Years the certificates and permissions are valid.
const VALID_YEARS: u32 = 10;

fn ssl(what: &str) -> impl Fn(openssl::error::ErrorStack) -> String + '_ {
    move |e| format!("{what}: {e}")
}

fn write(path: &Path, text: &[u8], private: bool) -> Result<(), String> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    if private {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn new_key() -> Result<PKey<Private>, String> {
    let group = EcGroup::from_curve_name(Nid::X9_62_PRIME256V1).map_err(ssl("EC group"))?;
    let ec = EcKey::generate(&group).map_err(ssl("EC key"))?;
    PKey::from_ec_key(ec).map_err(ssl("EC key"))
}

/// A certificate for `cn`, signed by `issuer` (self-signed when `None`).
fn certificate(
    cn: &str,
    key: &PKey<Private>,
    issuer: Option<(&X509, &PKey<Private>)>,
    serial: u32,
) -> Result<X509, String> {
    let mut name = X509NameBuilder::new().map_err(ssl("X509 name"))?;
    name.append_entry_by_nid(Nid::COMMONNAME, cn)
        .map_err(ssl("X509 name"))?;
    let name = name.build();
    let mut b = X509Builder::new().map_err(ssl("X509"))?;
    b.set_version(2).map_err(ssl("X509 version"))?;
    let serial = BigNum::from_u32(serial).map_err(ssl("serial"))?;
    let serial = Asn1Integer::from_bn(&serial).map_err(ssl("serial"))?;
    b.set_serial_number(&serial).map_err(ssl("serial"))?;
    b.set_subject_name(&name).map_err(ssl("subject"))?;
    b.set_issuer_name(issuer.map_or(&*name, |(c, _)| c.subject_name()))
        .map_err(ssl("issuer"))?;
    b.set_pubkey(key).map_err(ssl("public key"))?;
    let not_before = Asn1Time::days_from_now(0).map_err(ssl("validity"))?;
    let not_after = Asn1Time::days_from_now(365 * VALID_YEARS).map_err(ssl("validity"))?;
    b.set_not_before(&not_before).map_err(ssl("validity"))?;
    b.set_not_after(&not_after).map_err(ssl("validity"))?;
    let ca = issuer.is_none();
    let mut bc = BasicConstraints::new();
    if ca {
        bc.ca();
    }
    b.append_extension(bc.critical().build().map_err(ssl("basicConstraints"))?)
        .map_err(ssl("basicConstraints"))?;
    let mut ku = KeyUsage::new();
    if ca {
        // digitalSignature too: the CA signs the governance and permissions (S/MIME),
        // and OpenSSL's verifier refuses a signer without it.
        ku.key_cert_sign().crl_sign().digital_signature();
    } else {
        ku.digital_signature().key_agreement();
    }
    b.append_extension(ku.critical().build().map_err(ssl("keyUsage"))?)
        .map_err(ssl("keyUsage"))?;
    let signer = issuer.map_or(key, |(_, k)| k);
    b.sign(signer, MessageDigest::sha256())
        .map_err(ssl("sign certificate"))?;
    Ok(b.build())
}

/// `xml` as the S/MIME signed document (`openssl smime -sign -text`) DDS Security reads.
fn smime_sign(xml: &str, ca: &X509, ca_key: &PKey<Private>) -> Result<Vec<u8>, String> {
    let flags = Pkcs7Flags::DETACHED | Pkcs7Flags::TEXT;
    let certs = Stack::new().map_err(ssl("S/MIME"))?;
    let p7 = Pkcs7::sign(ca, ca_key, &certs, xml.as_bytes(), flags).map_err(ssl("S/MIME"))?;
    p7.to_smime(xml.as_bytes(), flags).map_err(ssl("S/MIME"))
}

/// `YYYY-MM-DDTHH:MM:SS` (UTC) for seconds since 1970, the validity format of a
/// permissions document.
fn xml_time(secs: u64) -> String {
    let s = crate::time::stamp_from_unix(secs); // YYYYMMDDTHHMMSSZ
    format!(
        "{}-{}-{}T{}:{}:{}",
        &s[0..4],
        &s[4..6],
        &s[6..8],
        &s[9..11],
        &s[11..13],
        &s[13..15]
    )
}

/// The domain governance document of the loop.
pub fn governance_xml() -> String {
    r#"<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range>
          <min>0</min>
          <max>232</max>
        </id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"#
    .to_string()
}

/// The `<domains>` of a permissions rule: every ROS 2 domain id.
const DOMAINS: &str = "        <domains>
          <id_range>
            <min>0</min>
            <max>232</max>
          </id_range>
        </domains>
";

/// The permissions document of `enclave`: a deny rule for the loop topics other
/// enclaves own, then publish and subscribe anything, valid from `not_before` to
/// `not_after` (`YYYY-MM-DDTHH:MM:SS`, UTC).
pub fn permissions_xml(enclave: &str, not_before: &str, not_after: &str) -> String {
    let denied: Vec<String> = WRITERS
        .iter()
        .filter(|(_, owner)| *owner != enclave)
        .map(|(t, _)| format!("            <topic>{t}</topic>"))
        .collect();
    let deny = if denied.is_empty() {
        String::new()
    } else {
        format!(
            r#"      <deny_rule>
{DOMAINS}        <publish>
          <topics>
{}
          </topics>
        </publish>
      </deny_rule>
"#,
            denied.join("\n")
        )
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{enclave}">
      <subject_name>CN={enclave}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
{deny}      <allow_rule>
{DOMAINS}        <publish>
          <topics>
            <topic>*</topic>
          </topics>
        </publish>
        <subscribe>
          <topics>
            <topic>*</topic>
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"#
    )
}

/// An error naming the first enclave of the loop that `dir` lacks, or a file of it.
pub fn check(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!(
            "no such directory (make one with acf keystore create {})",
            dir.display()
        ));
    }
    for e in ENCLAVES {
        if let Some(why) = acf_ros::security::enclave_missing(dir, e) {
            return Err(why);
        }
    }
    Ok(())
}

/// Create a keystore in `dir` (which must not hold one) with the loop's [`ENCLAVES`].
pub fn create(dir: &Path) -> Result<(), String> {
    if dir.join("enclaves").exists() || dir.join("private").exists() {
        return Err(format!(
            "{}: already holds a keystore (enclaves/ or private/); remove it or choose \
             another directory",
            dir.display()
        ));
    }
    let ca_key = new_key()?;
    let ca = certificate("acf-rotor keystore CA", &ca_key, None, 1)?;
    let ca_pem = ca.to_pem().map_err(ssl("CA certificate"))?;
    let pem_key = |k: &PKey<Private>| k.private_key_to_pem_pkcs8().map_err(ssl("private key"));
    write(&dir.join("private/ca.key.pem"), &pem_key(&ca_key)?, true)?;
    for f in ["ca", "identity_ca", "permissions_ca"] {
        write(&dir.join(format!("public/{f}.cert.pem")), &ca_pem, false)?;
    }
    let gov = governance_xml();
    let gov_p7s = smime_sign(&gov, &ca, &ca_key)?;
    write(&dir.join("enclaves/governance.xml"), gov.as_bytes(), false)?;
    write(&dir.join("enclaves/governance.p7s"), &gov_p7s, false)?;
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let not_before = xml_time(now);
    let not_after = xml_time(now + 86_400 * 365 * VALID_YEARS as u64);
    for (i, enclave) in ENCLAVES.iter().enumerate() {
        let d = enclave_dir(dir, enclave);
        let key = new_key()?;
        let cert = certificate(enclave, &key, Some((&ca, &ca_key)), 2 + i as u32)?;
        write(&d.join("key.pem"), &pem_key(&key)?, true)?;
        write(
            &d.join("cert.pem"),
            &cert.to_pem().map_err(ssl("certificate"))?,
            false,
        )?;
        write(&d.join("identity_ca.cert.pem"), &ca_pem, false)?;
        write(&d.join("permissions_ca.cert.pem"), &ca_pem, false)?;
        write(&d.join("governance.p7s"), &gov_p7s, false)?;
        let perm = permissions_xml(enclave, &not_before, &not_after);
        write(&d.join("permissions.xml"), perm.as_bytes(), false)?;
        write(
            &d.join("permissions.p7s"),
            &smime_sign(&perm, &ca, &ca_key)?,
            false,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validity_times_are_in_the_permissions_format() {
        assert_eq!(xml_time(951_786_061), "2000-02-29T01:01:01");
    }

    #[test]
    fn each_loop_topic_is_denied_to_every_enclave_but_its_owner() {
        for e in ENCLAVES {
            let p = permissions_xml(e, "2026-01-01T00:00:00", "2036-01-01T00:00:00");
            for (t, owner) in WRITERS {
                let in_deny = p
                    .split("<allow_rule>")
                    .next()
                    .is_some_and(|deny| deny.contains(&format!("<topic>{t}</topic>")));
                assert_eq!(in_deny, owner != e, "{e} / {t}");
            }
        }
    }

    #[test]
    fn a_created_keystore_has_every_file_and_signed_documents_that_verify() {
        let dir = std::env::temp_dir().join(format!("acf_ks_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        create(&dir).unwrap();
        for e in ENCLAVES {
            let d = enclave_dir(&dir, e);
            for f in acf_ros::security::ENCLAVE_FILES {
                assert!(d.join(f).is_file(), "{e}: {f}");
            }
            let cert = X509::from_pem(&std::fs::read(d.join("cert.pem")).unwrap()).unwrap();
            let ca =
                X509::from_pem(&std::fs::read(d.join("identity_ca.cert.pem")).unwrap()).unwrap();
            assert!(cert.verify(&ca.public_key().unwrap()).unwrap(), "{e}");
            let cn = cert
                .subject_name()
                .entries_by_nid(Nid::COMMONNAME)
                .next()
                .unwrap()
                .data()
                .as_slice()
                .to_vec();
            let cn = String::from_utf8(cn).unwrap();
            assert_eq!(cn, e);
            // The signed permissions verify against the CA and carry the XML.
            let p7s = std::fs::read(d.join("permissions.p7s")).unwrap();
            let (p7, content) = Pkcs7::from_smime(&p7s).unwrap();
            let mut store = openssl::x509::store::X509StoreBuilder::new().unwrap();
            store.add_cert(ca).unwrap();
            let store = store.build();
            let mut out = Vec::new();
            p7.verify(
                &Stack::new().unwrap(),
                &store,
                content.as_deref(),
                Some(&mut out),
                Pkcs7Flags::TEXT,
            )
            .unwrap();
            assert!(String::from_utf8(out).unwrap().contains(&format!("CN={e}")));
        }
        assert!(create(&dir)
            .unwrap_err()
            .contains("already holds a keystore"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
