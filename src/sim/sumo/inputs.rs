//! SUMO's input files checked before libsumo reads them: what SUMO would crash or hang on.
//!
//! libsumo reads XML through Xerces, which expands the entities a document type declares
//! (a few lines of nested entities grow into gigabytes: the "billion laughs"), and its network
//! loader takes a coordinate or length of `nan` on trust, to a segmentation fault later. No SUMO
//! file needs an entity declaration, and no network a number beyond [`MAX_NET_NUMBER`]; so the
//! configuration, the network and the route and additional files it names are read here first,
//! as a stream, and refused in one line naming the file, line, element and attribute.

use std::path::{Path, PathBuf};

use quick_xml::events::Event;

use super::types::{StartOptions, SumoInput};
use crate::error::{Error, Result};

/// Largest magnitude of a number in a network (m, m/s, ...): beyond the UTM coordinates of
/// any place on Earth (northings reach 1e7 m), and far below where SUMO's arithmetic breaks.
pub const MAX_NET_NUMBER: f64 = 1e8;

/// Network attributes that hold numbers that need only be finite: netconvert writes
/// `origBoundary` as +-1e10 when the input had no projection.
const FINITE: [&str; 1] = ["origBoundary"];

/// Network attributes that hold numbers (one, or a shape's coordinate pairs).
const NUMERIC: [&str; 15] = [
    "x",
    "y",
    "z",
    "length",
    "width",
    "speed",
    "shape",
    "convBoundary",
    "netOffset",
    "radius",
    "endOffset",
    "startPos",
    "endPos",
    "pos",
    "customShape",
];

/// Check every file a start reads: the configuration (and the files it names) or the
/// network, and the extra route files.
pub fn check(options: &StartOptions) -> Result<()> {
    let mut files: Vec<(PathBuf, bool)> = Vec::new();
    match &options.input {
        SumoInput::Config(config) => {
            for (path, is_net) in check_config(config)? {
                files.push((path, is_net));
            }
        }
        SumoInput::Net(net) => files.push((net.clone(), true)),
    }
    files.extend(options.routes.iter().map(|r| (r.clone(), false)));
    for (path, is_net) in files {
        check_file(&path, is_net)?;
    }
    Ok(())
}

/// Check a configuration and return the files it names (`true`: the network), resolved
/// against its folder, as SUMO resolves them.
fn check_config(config: &Path) -> Result<Vec<(PathBuf, bool)>> {
    // A missing config is SUMO's to report, as a missing network is.
    if !config.is_file() {
        return Ok(Vec::new());
    }
    let dir = config.parent().unwrap_or(Path::new(""));
    let mut named = Vec::new();
    scan(config, |element, key, value| {
        let is_net = element == "net-file";
        if key == "value" && (is_net || element == "route-files" || element == "additional-files") {
            for f in value.split([',', ' ']).filter(|f| !f.is_empty()) {
                named.push((dir.join(f), is_net));
            }
        }
        Ok(())
    })?;
    Ok(named)
}

/// What `inspect` reads of a configuration without starting it: its network and the named
/// routes (`<route id=".." edges=".."/>`) of its route and additional files.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigRoutes {
    /// The network it names.
    pub net: PathBuf,
    /// Every named route, in file order.
    pub routes: Vec<(String, Vec<String>)>,
}

/// Read a configuration's network and named routes as [`ConfigRoutes`], checking every file
/// as [`check`] does; compressed route files are not read.
pub fn config_routes(config: &Path) -> Result<ConfigRoutes> {
    let files = check_config(config)?;
    let net = files.iter().find(|(_, is_net)| *is_net).map(|(p, _)| p.clone()).ok_or_else(|| {
        Error::invalid(format!("SUMO configuration {}", config.display()), "names no network (<net-file value=\"...\"/> in <input>)")
    })?;
    let mut routes = Vec::new();
    for (path, is_net) in &files {
        check_file(path, *is_net)?;
        if *is_net || !path.is_file() || path.extension().is_some_and(|e| e == "gz") {
            continue;
        }
        elements(path, |element, attributes| {
            let get = |name: &str| attributes.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str());
            if let (true, Some(id), Some(edges)) = (element == "route", get("id"), get("edges")) {
                routes.push((id.to_string(), edges.split_whitespace().map(str::to_string).collect()));
            }
            Ok(())
        })?;
    }
    Ok(ConfigRoutes { net, routes })
}

/// Check one file; in a network every numeric attribute too. A file that is missing or
/// compressed is left to SUMO, whose own message names it.
fn check_file(path: &Path, is_net: bool) -> Result<()> {
    if !path.is_file() || path.extension().is_some_and(|e| e == "gz") {
        return Ok(());
    }
    scan(path, |element, key, value| {
        let bounded = NUMERIC.contains(&key);
        if is_net && (bounded || FINITE.contains(&key)) {
            for number in value.split([',', ' ']).filter(|n| !n.is_empty()) {
                match number.parse::<f64>() {
                    Ok(v) if v.is_finite() && (!bounded || v.abs() <= MAX_NET_NUMBER) => {}
                    _ => {
                        return Err(format!(
                            "element <{element}>, attribute `{key}`: `{}` is not a number SUMO can use, expected a finite number of at most {MAX_NET_NUMBER:e} in magnitude",
                            clip(number)
                        ));
                    }
                }
            }
            if is_net && element == "lane" && key == "width" && value.trim().parse::<f64>().is_ok_and(|w| w <= 0.0) {
                return Err(format!(
                    "element <lane>, attribute `width`: `{}` is not a width, expected a positive number of metres (leave it out for SUMO's default)",
                    clip(value)
                ));
            }
        }
        Ok(())
    })
}

/// Stream through an XML file, refusing entity declarations, and hand every attribute to
/// `visit` as (element, attribute, value); its error, with the file and line, is the check's.
fn scan(path: &Path, mut visit: impl FnMut(&str, &str, &str) -> std::result::Result<(), String>) -> Result<()> {
    elements(path, |element, attributes| attributes.iter().try_for_each(|(key, value)| visit(element, key, value)))
}

/// Stream through an XML file, refusing entity declarations, and hand every element to
/// `visit` with its attributes; its error, with the file and line, is the check's.
fn elements(path: &Path, mut visit: impl FnMut(&str, &[(String, String)]) -> std::result::Result<(), String>) -> Result<()> {
    let fail = |line: usize, what: String| Error::invalid(format!("SUMO input {}", path.display()), format!("line {line}: {what}"));
    let text = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let mut reader = quick_xml::Reader::from_reader(text.as_slice());
    let line_at = |pos: u64| 1 + text[..(pos as usize).min(text.len())].iter().filter(|b| **b == b'\n').count();
    let mut buf = Vec::new();
    loop {
        let at = reader.buffer_position();
        match reader.read_event_into(&mut buf) {
            Ok(Event::Eof) => return Ok(()),
            Ok(Event::DocType(d)) if d.windows(8).any(|w| w.eq_ignore_ascii_case(b"<!ENTITY")) => {
                return Err(fail(line_at(at), "declares XML entities (<!ENTITY>), which no SUMO file needs and which can grow without bound when expanded; remove the declarations".into()));
            }
            Ok(Event::Start(e) | Event::Empty(e)) => {
                let element = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                let mut attributes = Vec::new();
                for attr in e.attributes() {
                    let attr = attr.map_err(|err| fail(line_at(at), format!("element <{element}>: {err}")))?;
                    attributes
                        .push((String::from_utf8_lossy(attr.key.as_ref()).into_owned(), String::from_utf8_lossy(&attr.value).into_owned()));
                }
                visit(&element, &attributes).map_err(|what| fail(line_at(at), what))?;
            }
            // Malformed XML is SUMO's to report: its message says what and where.
            Err(_) => return Ok(()),
            Ok(_) => {}
        }
        buf.clear();
    }
}

/// At most 40 characters of a value, for a one-line message.
fn clip(s: &str) -> String {
    if s.chars().count() <= 40 { s.to_string() } else { format!("{}...", s.chars().take(40).collect::<String>()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    const NET: &str = "<net>\n  <location netOffset=\"0.00,0.00\" convBoundary=\"0.00,0.00,1000.00,10.50\"/>\n  <edge id=\"e\">\n    <lane id=\"e_0\" index=\"0\" speed=\"33.33\" length=\"1000.00\" shape=\"0.00,1.75 1000.00,1.75\"/>\n  </edge>\n</net>\n";

    #[test]
    fn a_sound_network_and_config_pass() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), "n.net.xml", NET);
        let cfg = write(dir.path(), "c.sumocfg", "<configuration><input><net-file value=\"n.net.xml\"/></input></configuration>");
        check(&StartOptions::config(&cfg)).unwrap();
        check(&StartOptions::net(dir.path().join("n.net.xml"))).unwrap();
        // The bundled nets pass, and every plain network that ships with SUMO (its game
        // folder: OpenStreetMap imports, hand-made nets, with `origBoundary` at -1e10).
        let bundled = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/ramp3/merge.sumocfg");
        check(&StartOptions::config(bundled)).unwrap();
        let game = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/sumo-home/tools/game");
        let mut nets = 0;
        for dir in std::fs::read_dir(&game).expect("scripts/setup.sh links .venv/sumo-home").flatten() {
            for f in std::fs::read_dir(dir.path()).into_iter().flatten().flatten() {
                if f.file_name().to_string_lossy().ends_with(".net.xml") {
                    check(&StartOptions::net(f.path())).unwrap_or_else(|e| panic!("{e}"));
                    nets += 1;
                }
            }
        }
        for cfg in std::fs::read_dir(&game).unwrap().flatten().filter(|f| f.file_name().to_string_lossy().ends_with(".sumocfg")) {
            check(&StartOptions::config(cfg.path())).unwrap_or_else(|e| panic!("{e}"));
        }
        assert!(nets >= 10, "{nets} nets in {}", game.display());
    }

    #[test]
    fn nan_and_huge_numbers_in_a_network_are_refused_by_file_line_and_attribute() {
        let dir = tempfile::tempdir().unwrap();
        for (bad, attr) in
            [("speed=\"33.33\"", "speed=\"nan\""), ("length=\"1000.00\"", "length=\"1e300\""), ("1000.00,1.75\"", "inf,1.75\"")]
        {
            let net = write(dir.path(), "n.net.xml", &NET.replace(bad, attr));
            let e = check(&StartOptions::net(&net)).unwrap_err().to_string();
            assert!(e.contains("n.net.xml") && e.contains("line 4") && e.contains("element <lane>"), "{e}");
            assert!(e.contains("expected a finite number of at most 1e8"), "{e}");
            assert!(!e.contains('\n') && e.len() < 400, "{e}");
        }
        // Through a config naming it, too.
        let cfg = write(dir.path(), "c.sumocfg", "<configuration><input><net-file value=\"n.net.xml\"/></input></configuration>");
        assert!(check(&StartOptions::config(&cfg)).unwrap_err().to_string().contains("n.net.xml"));
    }

    #[test]
    fn a_lane_of_no_width_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        for width in ["-3.5", "0"] {
            let net = write(dir.path(), "n.net.xml", &NET.replace("speed=\"33.33\"", &format!("speed=\"33.33\" width=\"{width}\"")));
            let e = check(&StartOptions::net(&net)).unwrap_err().to_string();
            assert!(e.contains("line 4") && e.contains("attribute `width`") && e.contains(&format!("`{width}` is not a width")), "{e}");
        }
    }

    #[test]
    fn entity_declarations_are_refused_in_any_input() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), "n.net.xml", NET);
        let laughs = "<?xml version=\"1.0\"?>\n<!DOCTYPE configuration [\n <!ENTITY a \"aaaaaaaaaa\">\n <!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">\n]>\n<configuration><input><net-file value=\"n.net.xml\"/></input><x v=\"&b;\"/></configuration>";
        let cfg = write(dir.path(), "c.sumocfg", laughs);
        let e = check(&StartOptions::config(&cfg)).unwrap_err().to_string();
        assert!(e.contains("c.sumocfg") && e.contains("line 2") && e.contains("declares XML entities"), "{e}");
        let routes = write(dir.path(), "r.rou.xml", &laughs.replace("configuration", "routes"));
        let e = check(&StartOptions::net(dir.path().join("n.net.xml")).with_routes(&routes)).unwrap_err().to_string();
        assert!(e.contains("r.rou.xml"), "{e}");
        // A document type without entities is fine.
        let plain = write(
            dir.path(),
            "p.sumocfg",
            "<!DOCTYPE configuration>\n<configuration><input><net-file value=\"n.net.xml\"/></input></configuration>",
        );
        check(&StartOptions::config(&plain)).unwrap();
    }
}
