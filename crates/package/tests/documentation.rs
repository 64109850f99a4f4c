//! The rendered documentation against the model descriptions it comes from: every variable of
//! every model on its FMU page, each model's section of docs/MODEL.md on its page, and
//! docs/INTERFACES.md exactly what the model descriptions and the packaged systems render (it is
//! generated; the systems are fmus/*.ssp, written by scripts/package).

use dct_package::documentation::{system, ModelDocument, Renderer};
use dct_package::{models, repo};

#[test]
fn every_page_lists_every_variable_and_carries_its_model_section() {
    let renderer = Renderer::new();
    let text = models::model_document().unwrap();
    let document = ModelDocument { text: &text };
    for model in models::read(&[]).unwrap() {
        let m = &model.interface;
        let html = renderer.fmu_page(m, Some(&document), &["documentation/x_ref.csv".into()]).unwrap();
        for v in &m.vars {
            assert!(html.contains(&format!("id=\"var-{}\"", v.name)), "{}: {}", m.model_identifier, v.name);
        }
        assert!(html.contains(&m.guid));
        let marked = text.contains(&format!("<!-- fmu: {} -->", m.model_identifier));
        assert_eq!(html.contains("<section id=\"model\""), marked, "{}", m.model_identifier);
        assert!(!html.contains("<a href=\"http"), "{}: the page links nothing outside the FMU", m.model_identifier);
    }
}

#[test]
fn interfaces_md_is_what_the_model_descriptions_and_the_systems_render() {
    let fmus = repo().join("fmus");
    let mut ssps: Vec<_> = std::fs::read_dir(&fmus)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ssp"))
        .collect();
    ssps.sort();
    assert!(!ssps.is_empty(), "{}/*.ssp missing: run scripts/package first", fmus.display());
    let systems: Vec<_> = ssps.iter().map(|p| system::read(p).unwrap()).collect();
    let interfaces = models::published().unwrap();
    let rendered = Renderer::new().interfaces(&interfaces, &systems).unwrap();
    let written = std::fs::read_to_string(repo().join("docs/INTERFACES.md")).unwrap();
    assert!(
        rendered == written,
        "docs/INTERFACES.md is stale: run `cargo run --release -p dct-package --bin interfaces`"
    );
}
