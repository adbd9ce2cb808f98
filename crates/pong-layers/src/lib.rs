//! Reads a crate's source with `syn` and checks how its modules use each other.
//!
//! Every `use` tree (groups, nested groups, renames, globs, `self` in a group) and every path
//! in code (expressions, types, patterns, and the arguments of macros that parse as
//! expressions) that starts with `crate::`, `super::` or `self::` is resolved to the module it
//! names: `super` chains climb from the module the path is written in (an inline `mod`
//! included), and climbing above the crate root is an error. A path to an item that a module
//! re-exports (`pub use b::Item` in `a`, then `crate::a::Item`) is followed to the module the
//! item comes from, so a re-export cannot hide an arrow.
//!
//! A file is a node: `src/lib.rs` and `src/main.rs` are the root, `src/a.rs` and
//! `src/a/mod.rs` are module `a`, `src/a/b.rs` is `a::b`, and an inline `mod` belongs to the
//! file it is written in. An arrow goes from a file to the file of each module it names,
//! except into the file's own submodules: a module's submodules are its parts (it declares
//! them and may re-export them), so only a part's use of its parent's items is an arrow.
//!
//! Two rules read the arrows: [`circles`] (no module depends on itself through others; checked
//! in every crate) and [`layer_violations`] (a crate's top-level modules form declared layers).

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use syn::punctuated::Punctuated;
use syn::visit::Visit;

/// A module path from the crate root (`[]` is the root).
pub type ModPath = Vec<String>;

/// One source file: where it is under `src/`, the module it is, and what it names.
#[derive(Debug)]
pub struct SourceFile {
    /// Path relative to `src/`, with `/` separators.
    pub rel: String,
    /// The module the file is.
    pub module: ModPath,
}

/// One use of a module: which file, which line, and the module named.
#[derive(Debug)]
pub struct Reference {
    /// Index into [`Analysis::files`].
    pub file: usize,
    /// Line of the path's first segment.
    pub line: usize,
    /// The path as written (`crate::a::{b, c}` is two references, `crate::a::b` and
    /// `crate::a::c`).
    pub written: String,
    /// The module the path names, after re-exports are followed.
    pub target: ModPath,
}

/// What a crate's source says about its modules.
#[derive(Debug, Default)]
pub struct Analysis {
    /// The files, in the order given.
    pub files: Vec<SourceFile>,
    /// Every path into the crate's own modules.
    pub references: Vec<Reference>,
    /// Files that do not parse and paths that climb above the crate root.
    pub errors: Vec<String>,
}

/// The module a file under `src/` is: `lib.rs`/`main.rs` → root, `a.rs` and `a/mod.rs` → `a`,
/// `a/b.rs` → `a::b`.
pub fn module_of(rel: &str) -> ModPath {
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    let is_root = parts.is_empty() && (stem == "lib" || stem == "main");
    if stem != "mod" && !is_root {
        parts.push(stem.to_string());
    }
    parts
}

/// What one module (a file or an inline `mod`) defines and imports.
#[derive(Default)]
struct ModuleInfo {
    file: usize,
    /// Names of items defined here (types, functions, constants, traits, modules, macros).
    defined: BTreeSet<String>,
    /// Names brought in by `use`, each with the absolute path it stands for (`None`: from
    /// outside the crate).
    imported: BTreeMap<String, Option<ModPath>>,
}

/// One path before resolution: the module it is written in, and its segments.
struct RawPath {
    file: usize,
    module: ModPath,
    line: usize,
    segments: Vec<(String, usize)>,
    /// Written in a `use` tree, where a first segment may name a submodule.
    in_use: bool,
}

/// Reads every file of one crate (`src` relative paths and their text).
pub fn analyse(sources: &[(String, String)]) -> Analysis {
    let mut analysis = Analysis::default();
    let mut parsed = Vec::new();
    for (i, (rel, text)) in sources.iter().enumerate() {
        analysis.files.push(SourceFile {
            rel: rel.clone(),
            module: module_of(rel),
        });
        match syn::parse_file(text) {
            Ok(f) => parsed.push(Some(f)),
            Err(e) => {
                let line = e.span().start().line;
                analysis
                    .errors
                    .push(format!("{rel}:{line}: does not parse: {e}"));
                parsed.push(None);
            }
        }
        let _ = i;
    }
    // Modules and what each defines.
    let mut modules: BTreeMap<ModPath, ModuleInfo> = BTreeMap::new();
    for (i, f) in parsed.iter().enumerate() {
        let module = analysis.files[i].module.clone();
        modules.entry(module.clone()).or_default().file = i;
        if let Some(f) = f {
            collect_definitions(&f.items, &module, i, &mut modules);
        }
    }
    // Every path into the crate, and what each module imports.
    let mut raw = Vec::new();
    for (i, f) in parsed.iter().enumerate() {
        if let Some(f) = f {
            let mut v = Collector {
                file: i,
                stack: vec![analysis.files[i].module.clone()],
                out: &mut raw,
                imports: Vec::new(),
            };
            v.visit_file(f);
            for (module, name, path) in v.imports {
                modules
                    .entry(module)
                    .or_default()
                    .imported
                    .insert(name, path);
            }
        }
    }
    let known: BTreeSet<ModPath> = modules.keys().cloned().collect();
    // `imported` was filled with paths written relative to their module; make them absolute.
    let relative: Vec<(ModPath, String, ModPath)> = modules
        .iter()
        .flat_map(|(m, info)| {
            info.imported
                .iter()
                .filter_map(|(n, p)| p.clone().map(|p| (m.clone(), n.clone(), p)))
                .collect::<Vec<_>>()
        })
        .collect();
    for (m, name, path) in relative {
        let abs = absolute(&m, &path, true, &known).ok().flatten();
        modules
            .get_mut(&m)
            .expect("known")
            .imported
            .insert(name, abs);
    }
    for r in raw {
        let written: Vec<&str> = r.segments.iter().map(|(s, _)| s.as_str()).collect();
        let written = written.join("::");
        let segs: ModPath = r.segments.iter().map(|(s, _)| s.clone()).collect();
        match absolute(&r.module, &segs, r.in_use, &known) {
            Err(()) => analysis.errors.push(format!(
                "{}:{}: `{written}` climbs above the crate root",
                analysis.files[r.file].rel, r.line
            )),
            Ok(None) => {}
            Ok(Some(abs)) => {
                if let Some(target) = resolve(&abs, &modules, 0) {
                    analysis.references.push(Reference {
                        file: r.file,
                        line: r.line,
                        written,
                        target,
                    });
                }
            }
        }
    }
    analysis
}

/// Records the items each module defines, inline modules included.
fn collect_definitions(
    items: &[syn::Item],
    module: &ModPath,
    file: usize,
    modules: &mut BTreeMap<ModPath, ModuleInfo>,
) {
    let info = modules.entry(module.clone()).or_default();
    info.file = file;
    let mut inline = Vec::new();
    for item in items {
        let name = match item {
            syn::Item::Const(i) => Some(i.ident.to_string()),
            syn::Item::Enum(i) => Some(i.ident.to_string()),
            syn::Item::Fn(i) => Some(i.sig.ident.to_string()),
            syn::Item::Macro(i) => i.ident.as_ref().map(|i| i.to_string()),
            syn::Item::Static(i) => Some(i.ident.to_string()),
            syn::Item::Struct(i) => Some(i.ident.to_string()),
            syn::Item::Trait(i) => Some(i.ident.to_string()),
            syn::Item::TraitAlias(i) => Some(i.ident.to_string()),
            syn::Item::Type(i) => Some(i.ident.to_string()),
            syn::Item::Union(i) => Some(i.ident.to_string()),
            syn::Item::Mod(m) => {
                if let Some((_, content)) = &m.content {
                    inline.push((m.ident.to_string(), content));
                }
                Some(m.ident.to_string())
            }
            _ => None,
        };
        if let Some(n) = name {
            info.defined.insert(n);
        }
    }
    for (name, content) in inline {
        let mut sub = module.clone();
        sub.push(name);
        collect_definitions(content, &sub, file, modules);
    }
}

/// Turns a path written in `module` into one from the crate root. `Ok(None)`: it leaves the
/// crate (an external crate, or a name this checker does not follow); `Err`: `super` climbs
/// above the root.
fn absolute(
    module: &ModPath,
    segs: &[String],
    in_use: bool,
    known: &BTreeSet<ModPath>,
) -> Result<Option<ModPath>, ()> {
    let Some(first) = segs.first() else {
        return Ok(None);
    };
    let (mut base, rest) = match first.as_str() {
        "crate" => (Vec::new(), &segs[1..]),
        "self" => (module.clone(), &segs[1..]),
        "super" => (module.clone(), segs),
        _ if in_use => {
            // A `use` path may start at a submodule of the module it is written in.
            let mut sub = module.clone();
            sub.push(first.clone());
            if known.contains(&sub) {
                (module.clone(), segs)
            } else {
                return Ok(None);
            }
        }
        _ => return Ok(None),
    };
    let mut rest = rest;
    while let Some(s) = rest.first().filter(|s| *s == "super") {
        let _ = s;
        if base.pop().is_none() {
            return Err(());
        }
        rest = &rest[1..];
    }
    base.extend(rest.iter().filter(|s| *s != "self").cloned());
    Ok(Some(base))
}

/// The module an absolute path names: its longest prefix that is a module, or, where the next
/// segment is a name that module imports rather than defines, the module that name comes from.
fn resolve(
    path: &[String],
    modules: &BTreeMap<ModPath, ModuleInfo>,
    depth: usize,
) -> Option<ModPath> {
    let k = (0..=path.len())
        .rev()
        .find(|&k| modules.contains_key(&path[..k]))?;
    let module = path[..k].to_vec();
    let (Some(name), false) = (path.get(k), depth > 16) else {
        return Some(module);
    };
    let info = &modules[&module];
    if info.defined.contains(name) {
        return Some(module);
    }
    match info.imported.get(name) {
        Some(Some(from)) => {
            let mut next = from.clone();
            next.extend(path[k + 1..].iter().cloned());
            resolve(&next, modules, depth + 1).or(Some(module))
        }
        Some(None) => None,
        None => Some(module),
    }
}

/// Walks one file, collecting paths into the crate and `use` bindings.
struct Collector<'a> {
    file: usize,
    /// The module being walked: the file's, then inline modules inside it.
    stack: Vec<ModPath>,
    out: &'a mut Vec<RawPath>,
    /// (module, bound name, path as written) of every `use`.
    imports: Vec<(ModPath, String, Option<ModPath>)>,
}

impl Collector<'_> {
    fn module(&self) -> ModPath {
        self.stack.last().cloned().unwrap_or_default()
    }

    fn use_tree(&mut self, tree: &syn::UseTree, prefix: &mut Vec<(String, usize)>) {
        let line_of = |i: &syn::Ident| i.span().start().line;
        let module = self.module();
        let emit = |me: &mut Self, segs: Vec<(String, usize)>, bound: Option<String>| {
            // The line of the segment that names the item, which in a group spread over
            // several lines is not the line of `crate`.
            let line = segs.last().map(|s| s.1).unwrap_or(0);
            if let Some(name) = bound {
                me.imports.push((
                    module.clone(),
                    name,
                    Some(segs.iter().map(|s| s.0.clone()).collect()),
                ));
            }
            me.out.push(RawPath {
                file: me.file,
                module: module.clone(),
                line,
                segments: segs,
                in_use: true,
            });
        };
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push((p.ident.to_string(), line_of(&p.ident)));
                self.use_tree(&p.tree, prefix);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                let mut segs = prefix.clone();
                let name = n.ident.to_string();
                let bound = if name == "self" {
                    prefix.last().map(|s| s.0.clone())
                } else {
                    segs.push((name.clone(), line_of(&n.ident)));
                    Some(name)
                };
                emit(self, segs, bound);
            }
            syn::UseTree::Rename(r) => {
                let mut segs = prefix.clone();
                if r.ident != "self" {
                    segs.push((r.ident.to_string(), line_of(&r.ident)));
                }
                emit(self, segs, Some(r.rename.to_string()));
            }
            syn::UseTree::Glob(_) => emit(self, prefix.clone(), None),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(t, prefix);
                }
            }
        }
    }
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        if u.leading_colon.is_none() {
            self.use_tree(&u.tree, &mut Vec::new());
        }
    }

    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        let mut sub = self.module();
        sub.push(m.ident.to_string());
        self.stack.push(sub);
        syn::visit::visit_item_mod(self, m);
        self.stack.pop();
    }

    fn visit_path(&mut self, p: &'ast syn::Path) {
        if p.leading_colon.is_none() {
            if let Some(first) = p.segments.first() {
                if ["crate", "super", "self"].contains(&first.ident.to_string().as_str()) {
                    self.out.push(RawPath {
                        file: self.file,
                        module: self.module(),
                        line: first.ident.span().start().line,
                        segments: p
                            .segments
                            .iter()
                            .map(|s| (s.ident.to_string(), s.ident.span().start().line))
                            .collect(),
                        in_use: false,
                    });
                }
            }
        }
        syn::visit::visit_path(self, p);
    }

    // `pub(in crate::a)` says who may see an item, not what it uses.
    fn visit_visibility(&mut self, _: &'ast syn::Visibility) {}

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        // Most macros in this workspace take expressions (`assert!`, `format!`, `vec!`).
        let args = m.parse_body_with(Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated);
        if let Ok(args) = args {
            for a in &args {
                self.visit_expr(a);
            }
        }
        syn::visit::visit_macro(self, m);
    }
}

/// The arrows between files: (from, to) → first reference, leaving out arrows into a file's
/// own submodules and to itself.
pub fn arrows(a: &Analysis) -> BTreeMap<(usize, usize), usize> {
    let file_of: BTreeMap<&ModPath, usize> = a
        .files
        .iter()
        .enumerate()
        .map(|(i, f)| (&f.module, i))
        .collect();
    let mut out = BTreeMap::new();
    for (n, r) in a.references.iter().enumerate() {
        let own = &a.files[r.file].module;
        if r.target.starts_with(own) {
            continue;
        }
        // The file holding the target: the longest prefix of it that is a file.
        let Some(to) = (0..=r.target.len())
            .rev()
            .find_map(|k| file_of.get(&r.target[..k].to_vec()).copied())
        else {
            continue;
        };
        if to != r.file {
            out.entry((r.file, to)).or_insert(n);
        }
    }
    out
}

/// Every import circle between files, each as `a.rs → b.rs → a.rs` with the line of each
/// arrow; one circle per set of files that reach each other.
pub fn circles(a: &Analysis) -> Vec<String> {
    let arrows = arrows(a);
    let n = a.files.len();
    let mut next = vec![Vec::new(); n];
    for &(from, to) in arrows.keys() {
        next[from].push(to);
    }
    let mut reported: BTreeSet<usize> = BTreeSet::new();
    let mut out = Vec::new();
    for start in 0..n {
        if reported.contains(&start) {
            continue;
        }
        // The shortest way back to `start`, by breadth-first search.
        let mut prev = vec![usize::MAX; n];
        let mut queue = VecDeque::from([start]);
        let mut back = None;
        while let Some(u) = queue.pop_front() {
            for &v in &next[u] {
                if v == start {
                    back = Some(u);
                    break;
                }
                if prev[v] == usize::MAX && v != start {
                    prev[v] = u;
                    queue.push_back(v);
                }
            }
            if back.is_some() {
                break;
            }
        }
        let Some(mut u) = back else { continue };
        let mut cycle = vec![start];
        while u != start {
            cycle.push(u);
            u = prev[u];
        }
        cycle[1..].reverse();
        cycle.push(start);
        let steps: Vec<String> = cycle
            .windows(2)
            .map(|w| {
                let r = &a.references[arrows[&(w[0], w[1])]];
                format!("{}:{} `{}`", a.files[w[0]].rel, r.line, r.written)
            })
            .collect();
        reported.extend(cycle.iter().copied());
        let names: Vec<&str> = cycle.iter().map(|&i| a.files[i].rel.as_str()).collect();
        out.push(format!("{} ({})", names.join(" → "), steps.join(", ")));
    }
    out
}

/// Arrows against declared layers. `layers` are top-level modules, lowest first: a module may
/// use itself and the layers below it. `helpers` sit below every layer: any module may use
/// them, and a helper may use only helpers. The root file (`lib.rs`) is the crate's face and
/// may use anything; every other top-level module must be a layer or a helper, and nothing but
/// the root may use an item defined in the root.
pub fn layer_violations(a: &Analysis, layers: &[&str], helpers: &[&str]) -> Vec<String> {
    let rank = |m: &str| -> Option<usize> {
        if helpers.contains(&m) {
            Some(0)
        } else {
            layers.iter().position(|l| *l == m).map(|p| p + 1)
        }
    };
    let mut out = Vec::new();
    for (i, f) in a.files.iter().enumerate() {
        if let Some(top) = f.module.first() {
            if rank(top).is_none() {
                out.push(format!("{}: module `{top}` is in no layer", f.rel));
            }
        }
        let _ = i;
    }
    for r in &a.references {
        let f = &a.files[r.file];
        let Some(from) = f.module.first() else {
            continue;
        };
        let Some(own) = rank(from) else { continue };
        let ok = match r.target.first() {
            None => false,
            Some(to) if to == from => true,
            Some(to) => match rank(to) {
                Some(0) => true,
                Some(t) => own > 0 && t < own,
                None => false,
            },
        };
        if !ok {
            let to = r.target.first().map_or("the crate root", String::as_str);
            out.push(format!(
                "{}:{}: `{from}` uses `{to}` (`{}`)",
                f.rel, r.line, r.written
            ));
        }
    }
    out
}

/// The `.rs` files under `src`, as (path relative to `src` with `/`, text), sorted.
pub fn read_sources(src: &Path) -> std::io::Result<Vec<(String, String)>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
        for entry in std::fs::read_dir(dir)? {
            let path = entry?.path();
            if path.is_dir() {
                walk(&path, out)?;
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
        Ok(())
    }
    let mut files = Vec::new();
    walk(src, &mut files)?;
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(src).expect("under src");
            let rel: Vec<String> = rel
                .iter()
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            Ok((rel.join("/"), std::fs::read_to_string(&p)?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crate_of(files: &[(&str, &str)]) -> Analysis {
        let sources: Vec<(String, String)> = files
            .iter()
            .map(|(p, t)| (p.to_string(), t.to_string()))
            .collect();
        analyse(&sources)
    }

    const LAYERS: [&str; 3] = ["low", "mid", "high"];

    #[test]
    fn files_are_modules() {
        assert_eq!(module_of("lib.rs"), Vec::<String>::new());
        assert_eq!(module_of("main.rs"), Vec::<String>::new());
        assert_eq!(module_of("a.rs"), vec!["a"]);
        assert_eq!(module_of("a/mod.rs"), vec!["a"]);
        assert_eq!(module_of("a/b.rs"), vec!["a", "b"]);
        assert_eq!(module_of("a/lib.rs"), vec!["a", "lib"]);
    }

    #[test]
    fn a_group_over_several_lines_is_read() {
        let a = crate_of(&[
            ("lib.rs", "mod low; mod high;"),
            (
                "low.rs",
                "use crate::{\n    high::Thing,\n    low::Other,\n};\n",
            ),
            ("high.rs", "pub struct Thing;"),
        ]);
        let bad = layer_violations(&a, &LAYERS, &[]);
        assert_eq!(
            bad,
            vec!["low.rs:2: `low` uses `high` (`crate::high::Thing`)"]
        );
    }

    #[test]
    fn nested_groups_and_renames_are_read() {
        let a = crate_of(&[
            ("lib.rs", ""),
            (
                "mid.rs",
                "use crate::{low::{self, a::{B as C}}, high::{x, y}};",
            ),
            ("low/mod.rs", ""),
            ("low/a.rs", "pub struct B;"),
            ("high.rs", "pub fn x() {} pub fn y() {}"),
        ]);
        let targets: Vec<String> = a.references.iter().map(|r| r.target.join("::")).collect();
        assert_eq!(targets, vec!["low", "low::a", "high", "high"]);
        assert_eq!(layer_violations(&a, &LAYERS, &[]).len(), 2);
    }

    #[test]
    fn paths_in_code_and_macros_are_read() {
        let a = crate_of(&[
            ("lib.rs", ""),
            (
                "low.rs",
                "fn f() -> crate::high::T { assert!(crate::mid::ok()); todo!() }",
            ),
            ("mid.rs", "pub fn ok() -> bool { true }"),
            ("high.rs", "pub struct T;"),
        ]);
        let bad = layer_violations(&a, &LAYERS, &[]);
        assert_eq!(bad.len(), 2, "{bad:?}");
    }

    #[test]
    fn super_chains_resolve_from_the_module_and_may_not_leave_the_crate() {
        let a = crate_of(&[
            ("lib.rs", ""),
            ("low/mod.rs", ""),
            // Two modules deep: two `super`s reach the root, a third climbs out.
            (
                "low/deep.rs",
                "use super::super::high::X;\nuse super::super::super::Y;\n",
            ),
            ("high.rs", "pub struct X;"),
        ]);
        assert_eq!(
            a.errors,
            vec!["low/deep.rs:2: `super::super::super::Y` climbs above the crate root"]
        );
        let bad = layer_violations(&a, &LAYERS, &[]);
        assert_eq!(
            bad,
            vec!["low/deep.rs:1: `low` uses `high` (`super::super::high::X`)"]
        );
        // An inline module is one deeper: there three `super`s reach the root.
        let a = crate_of(&[
            ("lib.rs", ""),
            ("low/deep.rs", "mod t { use super::super::super::high::X; }"),
            ("high.rs", "pub struct X;"),
        ]);
        assert!(a.errors.is_empty(), "{:?}", a.errors);
        assert_eq!(layer_violations(&a, &LAYERS, &[]).len(), 1);
    }

    #[test]
    fn helpers_are_below_every_layer() {
        let a = crate_of(&[
            ("lib.rs", ""),
            ("io.rs", "use crate::low::Thing;"),
            ("low.rs", "use crate::io::write; pub struct Thing;"),
            ("odd.rs", ""),
        ]);
        let bad = layer_violations(&a, &LAYERS, &["io"]);
        assert_eq!(
            bad,
            vec![
                "odd.rs: module `odd` is in no layer",
                "io.rs:1: `io` uses `low` (`crate::low::Thing`)",
            ]
        );
    }

    #[test]
    fn re_exports_are_followed() {
        // `low` names `crate::Thing`, which the root re-exports from `high`.
        let a = crate_of(&[
            ("lib.rs", "mod low; mod high; pub use high::Thing;"),
            ("low.rs", "fn f(_: crate::Thing) {}"),
            ("high.rs", "pub struct Thing;"),
        ]);
        assert_eq!(a.references.last().unwrap().target, vec!["high"]);
        assert_eq!(layer_violations(&a, &LAYERS, &[]).len(), 1);
    }

    #[test]
    fn a_two_file_circle_is_reported() {
        let a = crate_of(&[
            ("lib.rs", "mod a; mod b;"),
            ("a.rs", "pub struct A;\nfn f() { let _ = crate::b::B; }"),
            ("b.rs", "use crate::{\n    a::A,\n};\npub struct B;"),
        ]);
        assert_eq!(
            circles(&a),
            vec!["a.rs → b.rs → a.rs (a.rs:2 `crate::b::B`, b.rs:2 `crate::a::A`)"]
        );
    }

    #[test]
    fn a_circle_through_a_parent_is_reported_and_parts_are_not_circles() {
        // `m` re-exports its part `m::p`, and `p` uses `m`'s items: no circle.
        let a = crate_of(&[
            ("lib.rs", ""),
            ("m/mod.rs", "mod p; pub use p::P; pub struct M;"),
            ("m/p.rs", "use super::M; pub struct P;"),
        ]);
        assert!(circles(&a).is_empty(), "{:?}", circles(&a));
        // `x` uses `m::P` (from `m/p.rs`), which uses `x`: a circle.
        let a = crate_of(&[
            ("lib.rs", ""),
            ("m/mod.rs", "mod p; pub use p::P;"),
            ("m/p.rs", "use crate::x::X; pub struct P;"),
            ("x.rs", "use crate::m::P; pub struct X;"),
        ]);
        assert_eq!(circles(&a).len(), 1, "{:?}", circles(&a));
        assert!(
            circles(&a)[0].starts_with("m/p.rs → x.rs → m/p.rs"),
            "{:?}",
            circles(&a)
        );
    }

    #[test]
    fn outside_crates_and_absolute_paths_are_not_arrows() {
        let a = crate_of(&[
            ("lib.rs", ""),
            ("low.rs", "use std::fmt; use ::serde::Serialize; use serde_json::Value; fn f() { let _ = ::std::mem::size_of::<u8>(); }"),
        ]);
        assert!(a.references.is_empty(), "{:?}", a.references);
    }
}
