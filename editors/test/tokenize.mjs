// Tokenises every example and standard-library file with the VS Code TextMate grammar, through
// the engine VS Code itself uses (vscode-textmate with the Oniguruma regular expressions of
// vscode-oniguruma), and fails on any token with an `invalid` scope. Known snippets are checked
// too, both ways: numbers with exponents are numbers, `20px` is an invalid unit.
//
// Run from editors/: `npm ci && npm test` (the Rust test suite runs it when node_modules is there).

import { readFileSync, readdirSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const require = createRequire(import.meta.url);
const textmate = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const here = dirname(fileURLToPath(import.meta.url));
const repo = join(here, "..", "..");
const grammarPath = join(here, "..", "vscode", "syntaxes", "mgr.tmLanguage.json");

const wasm = readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;
await oniguruma.loadWASM(wasm);

const registry = new textmate.Registry({
  onigLib: Promise.resolve({
    createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
    createOnigString: (s) => new oniguruma.OnigString(s),
  }),
  loadGrammar: async (scope) =>
    scope === "source.mgr"
      ? textmate.parseRawGrammar(readFileSync(grammarPath, "utf8"), grammarPath)
      : null,
});
const grammar = await registry.loadGrammar("source.mgr");
if (!grammar) throw new Error("the grammar did not load");

/** Every token of a text: [line number, text, scopes]. */
function tokens(text) {
  const out = [];
  let state = textmate.INITIAL;
  text.split(/\r?\n/).forEach((line, n) => {
    const r = grammar.tokenizeLine(line, state);
    for (const t of r.tokens) {
      out.push([n + 1, line.slice(t.startIndex, t.endIndex), t.scopes]);
    }
    state = r.ruleStack;
  });
  return out;
}

const invalid = (scopes) => scopes.some((s) => s.startsWith("invalid"));
const failures = [];

const files = [];
for (const dir of ["examples", "stdlib"]) {
  for (const f of readdirSync(join(repo, dir)).sort()) {
    if (f.endsWith(".mgr")) files.push(join(dir, f));
  }
}
if (files.length < 20) failures.push(`only ${files.length} files found`);
for (const f of files) {
  for (const [n, text, scopes] of tokens(readFileSync(join(repo, f), "utf8"))) {
    if (invalid(scopes)) failures.push(`${f}:${n}: \`${text}\` is ${scopes.join(" ")}`);
  }
}

// Snippets whose scopes are known.
const numeric = (snippet) => {
  const ts = tokens(snippet).filter(([, t]) => t.trim() !== "");
  return ts.length === 1 && ts[0][2].includes("constant.numeric.mgr") && !invalid(ts[0][2]);
};
for (const n of ["12", "1.5", "1e3", "2.5e-3", "1e-9", "6E+2"]) {
  if (!numeric(n)) failures.push(`\`${n}\` is not one number: ${JSON.stringify(tokens(n))}`);
}
const unit = tokens("2.5e-3mm");
if (!(unit.length === 2 && unit[1][2].includes("keyword.other.unit.mgr"))) {
  failures.push(`\`2.5e-3mm\` is not a number and its unit: ${JSON.stringify(unit)}`);
}
for (const bad of ["20px", "1e3px"]) {
  if (!tokens(bad).some(([, , s]) => invalid(s))) failures.push(`\`${bad}\` is not marked invalid`);
}

if (failures.length) {
  console.error(failures.join("\n"));
  process.exit(1);
}
console.log(`tokenised ${files.length} files with the TextMate grammar: no invalid scopes`);
