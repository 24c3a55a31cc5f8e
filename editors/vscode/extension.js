// The behgraph extension: starts `beh lsp` (the language server of the behgraph package) for
// .beh files. The command is the setting `behgraph.server.command` (default: `beh lsp`, so
// `beh` must be on PATH, e.g. an activated virtual environment).
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const [command, ...args] = vscode.workspace
    .getConfiguration("behgraph")
    .get("server.command", ["beh", "lsp"]);
  const server = { command, args, transport: TransportKind.stdio };
  client = new LanguageClient(
    "behgraph",
    "behgraph (beh lsp)",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "beh" }] }
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
