//! The cohort's page, `index.html`: a row a subject (its contact sheet,
//! turntable, figures, uncertainty histogram and flags), self-contained
//! (inline CSS and SVG; the pictures by their paths relative to the page),
//! and the rules that flag a subject.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Figures, Histogram, Subject};

/// A bounding box whose centre is more than this many millimetres from
/// the template's is flagged.
pub const TEMPLATE_MM: f32 = 20.0;

/// A bounding box whose centre is more than this many millimetres from the
/// cohort's median centre is flagged.
pub const CENTRE_MM: f32 = 15.0;

/// The cohort rules (fiber count, centre) need this many subjects with figures.
const COHORT: usize = 3;

/// For each subject, the reasons it is flagged, each a sentence (none: it
/// looks fine):
///
/// - a failed subject: its error, and nothing else;
/// - its bounding box's centre more than `TEMPLATE_MM` from the template's (or at
///   a distance that is not a number);
/// - with at least 3 subjects with figures: its fiber count under half or
///   over twice their median, and its bounding box's centre more than
///   `CENTRE_MM` from their median centre (the median of each axis).
pub fn flags(subjects: &[Subject]) -> Vec<Vec<String>> {
    let cohort = Cohort::of(subjects);
    subjects.iter().map(|s| subject_flags(s, &cohort)).collect()
}

/// The cohort's medians the rules compare with; None with too few subjects.
struct Cohort {
    fibers: Option<f64>,
    centre: Option<[f64; 3]>,
}

impl Cohort {
    fn of(subjects: &[Subject]) -> Cohort {
        let figures: Vec<&Figures> = subjects.iter().filter_map(rendered).collect();
        let fibers = median(figures.iter().map(|f| f.fibers as f64).collect());
        let centres: Vec<[f64; 3]> =
            figures.iter().map(|f| centre(f)).filter(|c| c.iter().all(|x| x.is_finite())).collect();
        let centre = match [0, 1, 2].map(|axis| median(centres.iter().map(|c| c[axis]).collect())) {
            [Some(x), Some(y), Some(z)] => Some([x, y, z]),
            _ => None,
        };
        Cohort { fibers, centre }
    }
}

/// A subject's figures, unless it failed.
fn rendered(subject: &Subject) -> Option<&Figures> {
    subject.figures.as_ref().filter(|_| subject.error.is_none())
}

/// The median of `values`; None with fewer than `COHORT` of them.
fn median(mut values: Vec<f64>) -> Option<f64> {
    if values.len() < COHORT {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 { values[n / 2] } else { (values[n / 2 - 1] + values[n / 2]) / 2.0 })
}

fn centre(figures: &Figures) -> [f64; 3] {
    let [low, high] = figures.bounds;
    [0, 1, 2].map(|axis| (low[axis] as f64 + high[axis] as f64) / 2.0)
}

fn subject_flags(subject: &Subject, cohort: &Cohort) -> Vec<String> {
    if let Some(error) = &subject.error {
        return vec![error.clone()];
    }
    let Some(figures) = &subject.figures else {
        return vec!["It has no figures.".to_string()];
    };
    let mut flags = Vec::new();
    let distance = figures.template_distance_mm;
    if distance > TEMPLATE_MM || distance.is_nan() {
        flags.push(format!(
            "Its bounding box's centre is {distance:.1} mm from the template's (more than {TEMPLATE_MM} mm)."
        ));
    }
    if let Some(median) = cohort.fibers {
        let fibers = figures.fibers;
        if (fibers as f64) < median / 2.0 {
            flags.push(format!("Its {fibers} fibers are under half the cohort's median ({median})."));
        } else if fibers as f64 > median * 2.0 {
            flags.push(format!("Its {fibers} fibers are over twice the cohort's median ({median})."));
        }
    }
    if let Some(median) = cohort.centre {
        let c = centre(figures);
        let distance = (0..3).map(|axis| (c[axis] - median[axis]).powi(2)).sum::<f64>().sqrt();
        if distance > CENTRE_MM as f64 || distance.is_nan() {
            flags.push(format!(
                "Its bounding box's centre is {distance:.1} mm from the cohort's median centre \
                 (more than {CENTRE_MM} mm)."
            ));
        }
    }
    flags
}

/// Writes the cohort's page to `dir/index.html` (replacing the last run's)
/// through the project's output rule, and returns its path.
pub fn write(dir: &Path, subjects: &[Subject]) -> crate::Result<PathBuf> {
    let path = dir.join("index.html");
    crate::output::write_text(&path, true, &html(subjects))?;
    Ok(path)
}

const STYLE: &str = "body{font:14px/1.4 sans-serif;margin:16px;color:#222;background:#fff}
table{border-collapse:collapse}
th,td{border:1px solid #ccc;padding:4px 8px;vertical-align:top;text-align:left}
tr.flagged td{background:#fff3cd}
tr.failed td{background:#f8d7da}
.badge{display:inline-block;padding:0 6px;border-radius:8px;background:#b02a37;color:#fff;font-weight:bold}
.sheet img{max-width:480px;height:auto}
.turntable img{max-width:240px;height:auto}
ol,ul{margin:0;padding-left:18px}
.none,#loaded{color:#888}
svg text{font-size:10px;fill:#444}
svg rect{fill:#5b7ba6}";

/// Counts the pictures shown once the page has loaded (for the browser test).
const SCRIPT: &str = "window.addEventListener('load', function () {
  var images = document.images, shown = 0;
  for (var i = 0; i < images.length; i++) {
    if (images[i].complete && images[i].naturalWidth > 0) shown++;
  }
  document.getElementById('loaded').textContent = 'loaded ' + shown + ' of ' + images.length;
});";

/// The cohort's page: a summary, then a row a subject in the given order.
/// It reads without scripts; its one script only counts the pictures shown.
pub fn html(subjects: &[Subject]) -> String {
    let flags = flags(subjects);
    let failed = subjects.iter().filter(|s| s.error.is_some()).count();
    let flagged = subjects.iter().zip(&flags).filter(|(s, f)| s.error.is_none() && !f.is_empty()).count();
    let title = format!("fiberpencil QC: {}", count(subjects.len(), "subject"));
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
         <style>\n{STYLE}\n</style>\n</head>\n<body>\n<h1>{title}</h1>\n\
         <p class=\"summary\">{}: {failed} failed, {flagged} flagged. <span id=\"loaded\"></span></p>\n\
         <p class=\"rules\">Flagged: a bounding box's centre more than {TEMPLATE_MM} mm from the template's; with 3 \
         subjects or more, a fiber count under half or over twice the cohort's median, or a bounding box's \
         centre more than {CENTRE_MM} mm from the cohort's median centre.</p>\n<table>\n\
         <thead><tr><th>subject</th><th>contact sheet</th><th>turntable</th><th>figures</th>\
         <th>uncertainty</th><th>flags</th></tr></thead>\n<tbody>\n",
        count(subjects.len(), "subject"),
    );
    for (subject, flags) in subjects.iter().zip(&flags) {
        out.push_str(&row(subject, flags));
    }
    let _ = write!(out, "</tbody>\n</table>\n<script>\n{SCRIPT}\n</script>\n</body>\n</html>\n");
    out
}

/// "1 subject", "5 subjects".
fn count(n: usize, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}

/// A subject's row: a failed one's name and error, else its pictures,
/// figures, histogram and flags.
fn row(subject: &Subject, flags: &[String]) -> String {
    let name = format!("<td class=\"name\" title=\"{}\">{}</td>", escape(&subject.file), escape(&subject.name));
    if let Some(error) = &subject.error {
        return format!(
            "<tr class=\"subject failed\">{name}<td class=\"error\" colspan=\"5\"><span class=\"badge\">failed</span> \
             {}</td></tr>\n",
            escape(error)
        );
    }
    let class = if flags.is_empty() { "subject" } else { "subject flagged" };
    let (figures, histogram) = match &subject.figures {
        Some(f) => (figures_cell(f), histogram_svg(&f.histogram)),
        None => ("<span class=\"none\">no figures</span>".to_string(), String::new()),
    };
    format!(
        "<tr class=\"{class}\">{name}<td class=\"sheet\">{}</td><td class=\"turntable\">{}</td>\
         <td class=\"figures\">{figures}</td><td class=\"histogram\">{histogram}</td>\
         <td class=\"flags\">{}</td></tr>\n",
        picture(subject.sheet.as_deref(), "contact sheet", &subject.name),
        picture(subject.turntable.as_deref(), "turntable", &subject.name),
        flags_cell(flags),
    )
}

/// A picture at `path` (relative to the page), linked to itself at full size.
fn picture(path: Option<&str>, what: &str, name: &str) -> String {
    match path {
        Some(path) => {
            let src = escape(&url_path(path));
            let alt = escape(&format!("{what} of {name}"));
            format!("<a href=\"{src}\"><img src=\"{src}\" alt=\"{alt}\" loading=\"eager\"></a>")
        }
        None => format!("<span class=\"none\">no {what}</span>"),
    }
}

fn flags_cell(flags: &[String]) -> String {
    if flags.is_empty() {
        return "<span class=\"none\">none</span>".to_string();
    }
    let reasons: String = flags.iter().map(|f| format!("<li>{}</li>", escape(f))).collect();
    format!("<span class=\"badge\">flagged</span><ul>{reasons}</ul>")
}

fn figures_cell(f: &Figures) -> String {
    let corner = |c: [f32; 3]| format!("({:.1}, {:.1}, {:.1})", c[0], c[1], c[2]);
    let levels: String = f
        .levels
        .iter()
        .map(|l| format!("<li>{}, {} to {}</li>", count(l.fibers, "fiber"), num(l.low as f64), num(l.high as f64)))
        .collect();
    format!(
        "{}, {}<br>bounds {} to {} mm<br>levels:<ol class=\"levels\">{levels}</ol>uncertainty: {}<br>\
         {:.1} mm from the template",
        count(f.fibers, "fiber"),
        count(f.points, "point"),
        corner(f.bounds[0]),
        corner(f.bounds[1]),
        escape(&f.uncertainty),
        f.template_distance_mm,
    )
}

/// The histogram's bars' area, in pixels.
const BARS_W: f64 = 200.0;
const BARS_H: f64 = 60.0;

/// The histogram as an SVG bar chart: its range below, bars scaled to the
/// largest count, each with its range and count as its title.
fn histogram_svg(h: &Histogram) -> String {
    let most = h.counts.iter().copied().max().unwrap_or(0);
    let n = h.counts.len();
    let width = BARS_W / n.max(1) as f64;
    let edge = |i: usize| h.low + (h.high - h.low) * i as f64 / n as f64;
    let mut bars = String::new();
    for (i, &c) in h.counts.iter().enumerate() {
        let height = if most == 0 { 0.0 } else { BARS_H * c as f64 / most as f64 };
        let _ = write!(
            bars,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{height:.2}\"><title>{} to {}: {c}</title></rect>",
            i as f64 * width,
            BARS_H - height,
            width,
            num(edge(i)),
            num(edge(i + 1)),
        );
    }
    format!(
        "<svg width=\"{BARS_W}\" height=\"{}\" aria-label=\"uncertainty \
         histogram\">{bars}<line x1=\"0\" y1=\"{BARS_H}\" x2=\"{BARS_W}\" y2=\"{BARS_H}\" stroke=\"#888\"/>\
         <text x=\"0\" y=\"{}\">{}</text><text x=\"{BARS_W}\" y=\"{}\" text-anchor=\"end\">{}</text></svg>",
        BARS_H + 14.0,
        BARS_H + 12.0,
        num(h.low),
        BARS_H + 12.0,
        num(h.high),
    )
}

/// A number with 4 significant digits at most (NaN and infinities as such).
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { "0".to_string() } else { format!("{x}") };
    }
    let magnitude = x.abs();
    if !(1e-3..1e6).contains(&magnitude) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - magnitude.log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// `text` safe in HTML text and in quoted attributes.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A relative path as a URL path: every byte but letters, digits, `-._~`
/// and the `/` between folders percent-encoded (spaces, `#`, `?`, `:`...).
fn url_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qc::LevelFigures;

    /// A subject with `fibers` fibers in a 100 mm box centred on `centre`.
    fn subject(name: &str, fibers: usize, centre: [f32; 3], template_mm: f32) -> Subject {
        let figures = Figures {
            fibers,
            points: fibers * 10,
            bounds: [centre.map(|c| c - 50.0), centre.map(|c| c + 50.0)],
            levels: vec![
                LevelFigures { fibers: fibers / 2, low: 0.0, high: 0.25 },
                LevelFigures { fibers: fibers - fibers / 2, low: 0.25, high: 1.0 },
            ],
            uncertainty: "FA".to_string(),
            histogram: Histogram { low: 0.0, high: 1.0, counts: vec![1, 4, 2, 0] },
            template_distance_mm: template_mm,
        };
        Subject {
            file: format!("data/{name}.vtk"),
            name: name.to_string(),
            error: None,
            figures: Some(figures),
            sheet: Some(format!("{name}.sheet.png")),
            turntable: Some(format!("{name}.turntable.gif")),
        }
    }

    fn failed(name: &str, error: &str) -> Subject {
        Subject {
            file: format!("data/{name}.vtk"),
            name: name.to_string(),
            error: Some(error.to_string()),
            figures: None,
            sheet: None,
            turntable: None,
        }
    }

    fn of_fibers(counts: &[usize]) -> Vec<Subject> {
        counts.iter().enumerate().map(|(i, &n)| subject(&format!("s{i}"), n, [0.0; 3], 0.0)).collect()
    }

    fn of_centres(centres: &[[f32; 3]]) -> Vec<Subject> {
        centres.iter().enumerate().map(|(i, &c)| subject(&format!("s{i}"), 100, c, 0.0)).collect()
    }

    /// How many reasons each subject has.
    fn counts(subjects: &[Subject]) -> Vec<usize> {
        flags(subjects).iter().map(Vec::len).collect()
    }

    #[test]
    fn a_failed_subject_is_flagged_with_its_error_only() {
        let mut broken = subject("a", 1, [500.0; 3], 900.0);
        broken.error = Some("a.vtk holds no fibers".to_string());
        let cohort = [broken, subject("b", 100, [0.0; 3], 0.0), subject("c", 100, [0.0; 3], 0.0)];
        assert_eq!(flags(&cohort), vec![vec!["a.vtk holds no fibers".to_string()], vec![], vec![]]);
        assert_eq!(flags(&[failed("x", "could not read x.vtk")])[0], ["could not read x.vtk"]);
    }

    #[test]
    fn the_template_rule_flags_more_than_20_mm() {
        assert_eq!(TEMPLATE_MM, 20.0);
        let cohort = [20.0, 20.01, f32::NAN, f32::INFINITY, 0.0].map(|d| subject("s", 100, [0.0; 3], d));
        assert_eq!(counts(&cohort), [0, 1, 1, 1, 0]);
        let reasons = flags(&cohort);
        assert!(reasons[1][0].contains("20.0 mm from the template's"), "{:?}", reasons[1]);
        assert!(reasons[2][0].contains("NaN mm"), "{:?}", reasons[2]);
        // A cohort of one still has the template.
        assert_eq!(counts(&[subject("s", 100, [0.0; 3], 25.0)]), [1]);
    }

    #[test]
    fn the_fiber_rule_flags_under_half_or_over_twice_the_median() {
        assert_eq!(counts(&of_fibers(&[100, 100, 50])), [0, 0, 0]);
        assert_eq!(counts(&of_fibers(&[100, 100, 49])), [0, 0, 1]);
        assert_eq!(counts(&of_fibers(&[100, 100, 200])), [0, 0, 0]);
        assert_eq!(counts(&of_fibers(&[100, 100, 201])), [0, 0, 1]);
        let reasons = flags(&of_fibers(&[100, 100, 49, 201]));
        assert_eq!(reasons[2], ["Its 49 fibers are under half the cohort's median (100)."]);
        assert_eq!(reasons[3], ["Its 201 fibers are over twice the cohort's median (100)."]);
        // An even cohort's median is the mean of its middle two: 150.
        assert_eq!(counts(&of_fibers(&[100, 200, 74, 300])), [0, 0, 1, 0]);
        assert_eq!(counts(&of_fibers(&[100, 200, 75, 300])), [0, 0, 0, 0]);
    }

    #[test]
    fn the_cohort_rules_need_three_subjects_with_figures() {
        assert_eq!(counts(&of_fibers(&[1])), [0]);
        assert_eq!(counts(&of_fibers(&[1, 1000])), [0, 0]);
        assert_eq!(counts(&of_centres(&[[0.0; 3], [300.0; 3]])), [0, 0]);
        // Failed subjects do not count, nor take part in the median.
        let mut cohort = of_fibers(&[100, 1000]);
        cohort.insert(1, failed("x", "x failed."));
        assert_eq!(counts(&cohort), [0, 1, 0]);
        cohort.push(subject("d", 100, [0.0; 3], 0.0));
        assert_eq!(counts(&cohort), [0, 1, 1, 0]);
    }

    #[test]
    fn the_centre_rule_flags_more_than_15_mm_from_the_median_centre() {
        assert_eq!(CENTRE_MM, 15.0);
        assert_eq!(counts(&of_centres(&[[0.0; 3], [0.0; 3], [15.0, 0.0, 0.0]])), [0, 0, 0]);
        assert_eq!(counts(&of_centres(&[[0.0; 3], [0.0; 3], [15.1, 0.0, 0.0]])), [0, 0, 1]);
        // The distance is Euclidean: 9, 12, 0 is 15 mm away.
        assert_eq!(counts(&of_centres(&[[0.0; 3], [0.0; 3], [9.0, 12.0, 0.0]])), [0, 0, 0]);
        let reasons = flags(&of_centres(&[[0.0; 3], [0.0; 3], [9.0, 12.1, 0.0]]));
        assert_eq!(
            reasons[2],
            ["Its bounding box's centre is 15.1 mm from the cohort's median centre (more than 15 mm)."]
        );
        // Per-axis medians: 10, 10, 0, the centre of none of them.
        let cohort = of_centres(&[[0.0; 3], [10.0, 100.0, 0.0], [100.0, 10.0, 0.0]]);
        assert_eq!(counts(&cohort), [0, 1, 1]);
    }

    #[test]
    fn nan_figures_neither_panic_nor_spoil_the_cohort() {
        let mut cohort = of_centres(&[[0.0; 3], [0.0; 3], [0.0; 3], [f32::NAN; 3]]);
        cohort[3].figures.as_mut().unwrap().template_distance_mm = f32::NAN;
        cohort[3].figures.as_mut().unwrap().histogram = Histogram { low: f64::NAN, high: 1.0, counts: vec![] };
        assert_eq!(counts(&cohort), [0, 0, 0, 2]);
        let page = html(&cohort);
        assert!(page.contains("(NaN, NaN, NaN)"), "{page}");
        assert!(page.contains(">NaN</text>"), "{page}");
    }

    #[test]
    fn escape_makes_text_inert() {
        assert_eq!(escape("<script>alert(1)</script>"), "&lt;script&gt;alert(1)&lt;/script&gt;");
        assert_eq!(escape("&\"'"), "&amp;&quot;&#39;");
        assert_eq!(escape("plain é"), "plain é");
    }

    #[test]
    fn picture_paths_are_url_and_html_escaped() {
        assert_eq!(url_path("out/sub 1#a?&:b.png"), "out/sub%201%23a%3F%26%3Ab.png");
        assert_eq!(url_path("é.png"), "%C3%A9.png");
        let mut s = subject("s", 100, [0.0; 3], 0.0);
        s.sheet = Some("a \"b\" <c>.png".to_string());
        let page = html(&[s]);
        assert!(page.contains("<img src=\"a%20%22b%22%20%3Cc%3E.png\""), "{page}");
        assert!(page.contains("loading=\"eager\""));
    }

    #[test]
    fn the_page_has_a_title_a_summary_and_a_row_a_subject_in_order() {
        let mut cohort = vec![subject("b<i>", 100, [0.0; 3], 30.0), failed("a", "a.vtk: <script>&\"'")];
        cohort.push(subject("c", 100, [0.0; 3], 0.0));
        cohort[0].file = "in/\"b\".vtk".to_string();
        let page = html(&cohort);
        assert!(page.contains("<title>fiberpencil QC: 3 subjects</title>"));
        assert!(page.contains("3 subjects: 1 failed, 1 flagged."), "{page}");
        assert_eq!(page.matches("<tr class=\"subject").count(), 3);
        let rows: Vec<&str> = page.split("<tr class=\"subject").skip(1).collect();
        assert!(rows[0].starts_with(" flagged\"><td class=\"name\" title=\"in/&quot;b&quot;.vtk\">b&lt;i&gt;</td>"));
        assert!(rows[1].starts_with(" failed\">") && rows[1].contains("a.vtk: &lt;script&gt;&amp;&quot;&#39;"));
        assert!(!rows[1].contains("<img"), "{}", rows[1]);
        assert!(rows[2].starts_with("\">") && rows[2].contains("<span class=\"none\">none</span>"));
        assert_eq!(page.matches("<img ").count(), 4);
        assert!(!page.contains("<script>&") && page.matches("<script>").count() == 1);
        assert!(!page.contains("http:") && !page.contains("https:") && !page.contains("<link"));
        assert_eq!(html(&[]).matches("fiberpencil QC: 0 subjects").count(), 2);
        assert!(html(&cohort[2..]).contains("fiberpencil QC: 1 subject</title>"));
    }

    #[test]
    fn the_figures_show_counts_bounds_levels_and_source() {
        let page = html(&[subject("s", 100, [1.0, 2.0, 3.0], 4.25)]);
        assert!(page.contains("100 fibers, 1000 points"), "{page}");
        assert!(page.contains("bounds (-49.0, -48.0, -47.0) to (51.0, 52.0, 53.0) mm"), "{page}");
        assert!(page.contains("<li>50 fibers, 0 to 0.25</li><li>50 fibers, 0.25 to 1</li>"), "{page}");
        assert!(page.contains("uncertainty: FA<br>4.2 mm from the template"), "{page}");
    }

    #[test]
    fn the_histogram_scales_bars_to_the_largest_count() {
        let svg = histogram_svg(&Histogram { low: 0.0, high: 1.0, counts: vec![1, 4, 2, 0] });
        assert_eq!(svg.matches("<rect ").count(), 4);
        assert!(svg.contains("y=\"45.00\" width=\"50.00\" height=\"15.00\"><title>0 to 0.25: 1</title>"), "{svg}");
        assert!(svg.contains("x=\"50.00\" y=\"0.00\" width=\"50.00\" height=\"60.00\"><title>0.25 to 0.5: 4</title>"));
        assert!(svg.contains("height=\"0.00\"><title>0.75 to 1: 0</title>"));
        assert!(svg.contains(">0</text>") && svg.contains(">1</text>"));
        let empty = histogram_svg(&Histogram { low: 0.0, high: 0.0, counts: vec![0, 0] });
        assert!(empty.contains("height=\"0.00\"><title>0 to 0: 0</title>"), "{empty}");
    }

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(0.001234567), "0.001235");
        assert_eq!(num(123.456), "123.5");
        assert_eq!(num(-12345.0), "-12345");
        assert_eq!(num(1e-7), "1.000e-7");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn write_replaces_the_page() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("index.html"), "old").unwrap();
        let path = write(dir.path(), &[subject("s", 1, [0.0; 3], 0.0)]).unwrap();
        assert_eq!(path, dir.path().join("index.html"));
        assert!(std::fs::read_to_string(path).unwrap().starts_with("<!DOCTYPE html>"));
    }
}
