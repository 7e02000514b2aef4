//! The parameters every node declares (name, type and default, description, constraints,
//! read-only flag), against the snapshot in tests/reference/outputs/declarations.txt:
//! a change of what `ros2 param describe` or a params file sees is a change of contract
//! and must show up here. `ACF_UPDATE_DECLARATIONS=1 cargo test --test declarations`
//! stores the current ones.

use acf_common::ParamDecl;

fn dump(node: &str, decls: &[ParamDecl]) -> String {
    let mut out = String::new();
    for d in decls {
        let rules: Vec<String> = d.constraints.iter().map(|c| c.to_string()).collect();
        out.push_str(&format!(
            "{node} {} : {} = {}{} # {} [{}]\n",
            d.name,
            d.kind(),
            d.default.describe(),
            if d.read_only { " (read-only)" } else { "" },
            d.description,
            rules.join("; ")
        ));
    }
    out
}

#[test]
fn declarations_match_the_snapshot() {
    let text = [
        dump("rotor_sim", &rotor_sim_node::params::declarations()),
        dump("hub_analyzer", &hub_analyzer::node_params::declarations()),
        dump(
            "acf_controller",
            &acf_controller::node_params::declarations(),
        ),
    ]
    .concat();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference/outputs/declarations.txt");
    if std::env::var_os("ACF_UPDATE_DECLARATIONS").is_some() {
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).expect("snapshot exists");
    for (i, (a, b)) in want.lines().zip(text.lines()).enumerate() {
        assert_eq!(a, b, "declaration {} differs", i + 1);
    }
    assert_eq!(
        want.lines().count(),
        text.lines().count(),
        "number of declarations"
    );
}
