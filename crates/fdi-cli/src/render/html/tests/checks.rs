//! Checks of the generated markup: well-formedness, finite coordinates, and the lookup of a
//! coupling's section and of plots by title.

/// Checks that every element opened is closed in order (HTML void elements and `/>` excepted),
/// and that no raw `<` or `>` appears outside tags. Returns the first problem.
pub(super) fn check_well_formed(html: &str) -> Result<(), String> {
    const VOID: [&str; 6] = ["meta", "br", "hr", "img", "input", "link"];
    let mut stack: Vec<String> = Vec::new();
    let mut rest = html;
    while let Some(start) = rest.find(['<', '>']) {
        if rest[start..].starts_with('>') {
            return Err(format!("stray '>' near {:?}", &rest[start.saturating_sub(40)..start + 1]));
        }
        let after = &rest[start + 1..];
        let end = after.find('>').ok_or("unterminated tag")?;
        let tag = &after[..end];
        if tag.contains('<') {
            return Err(format!("'<' inside a tag: {tag:?}"));
        }
        rest = &after[end + 1..];
        if tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().ok_or_else(|| format!("closing </{name}> without opening"))?;
            if open != name.trim() {
                return Err(format!("<{open}> closed by </{name}>"));
            }
            if open == "style" || open == "title" {
                continue;
            }
        } else {
            let name =
                tag.split(|c: char| c.is_whitespace() || c == '/').next().unwrap_or("").to_owned();
            if name.is_empty() {
                return Err(format!("empty tag near {tag:?}"));
            }
            if !(tag.ends_with('/') || VOID.contains(&name.as_str())) {
                stack.push(name);
            }
        }
    }
    if stack.is_empty() { Ok(()) } else { Err(format!("unclosed elements: {stack:?}")) }
}

/// Every value of a numeric SVG attribute (coordinates, sizes, points, path data).
fn numeric_attributes(html: &str) -> Vec<(String, String)> {
    const NAMES: [&str; 14] = [
        "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height", "points", "d",
        "viewBox",
    ];
    let mut out = Vec::new();
    for name in NAMES {
        let pat = format!(" {name}=\"");
        let mut rest = html;
        while let Some(pos) = rest.find(&pat) {
            let after = &rest[pos + pat.len()..];
            let end = after.find('"').expect("attribute closed");
            out.push((name.to_owned(), after[..end].to_owned()));
            rest = &after[end..];
        }
    }
    out
}

pub(super) fn assert_finite_coordinates(html: &str) {
    let attrs = numeric_attributes(html);
    assert!(attrs.len() > 10, "expected SVG coordinates");
    for (name, value) in attrs {
        for token in value.split([' ', ',', 'M', 'L']).filter(|t| !t.is_empty()) {
            let v: f64 = token
                .parse()
                .unwrap_or_else(|_| panic!("{name}={value:?}: {token:?} is not a number"));
            assert!(v.is_finite() && v.abs() <= 1e5, "{name}={value:?} out of range");
        }
    }
}

/// The HTML of the section with the given anchor.
pub(super) fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("<section class=\"coupling\" id=\"{id}\">");
    let start = html.find(&open).unwrap_or_else(|| panic!("no section {id}"));
    let len = html[start..].find("</section>").expect("section closed");
    &html[start..start + len]
}

/// The `<svg>` elements of `html` whose title contains `title`.
pub(super) fn plots_titled<'a>(html: &'a str, title: &str) -> Vec<&'a str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(pos) = rest.find("<svg") {
        let len = rest[pos..].find("</svg>").expect("svg closed") + "</svg>".len();
        let plot = &rest[pos..pos + len];
        if plot.contains(&format!("<title>{title}")) {
            out.push(plot);
        }
        rest = &rest[pos + len..];
    }
    out
}
