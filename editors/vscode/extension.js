// kinfk's VS Code client: starts `kinfk lsp` (stdio) for *.urdf and *.xacro files, whatever
// language mode they are shown in (plain text, or XML through files.associations).
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate() {
  const [command, ...args] = vscode.workspace.getConfiguration("kinfk").get("command", ["kinfk", "lsp"]);
  const server = { command, args };
  client = new LanguageClient(
    "kinfk",
    "kinfk",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", pattern: "**/*.urdf" },
        { scheme: "file", pattern: "**/*.xacro" },
      ],
    },
  );
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
