"""The JSON-RPC protocol as the server speaks it to a client that sends malformed messages: a
request whose params do not fit its method is answered with InvalidParams (-32602) naming the
field (pygls only logged it and left the client waiting), with no "Error in server" pop-up
beside that answer, and a change to a document that was never opened is ignored with a warning
(pygls raised a KeyError)."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from typing import Any, cast

from cattrs import transform_error
from cattrs.errors import ClassValidationError
from lsprotocol import types
from pygls.exceptions import JsonRpcException, JsonRpcInvalidParams
from pygls.protocol import LanguageServerProtocol, lsp_method

logger = logging.getLogger("pygls.beh")


class AnsweredInvalidParams(JsonRpcInvalidParams):
    """InvalidParams already sent to the client as the request's answer: raised on so that pygls
    drops the message, and not reported again (no "Error in server" pop-up)."""


class BehProtocol(LanguageServerProtocol):
    def structure_message(self, data: dict[str, Any]) -> Any:
        try:
            return super().structure_message(data)
        except JsonRpcException as error:
            if _is_request(data):
                answer = _invalid_params(error)
                # pygls's MsgId has no None, though JSON-RPC answers an unreadable id with null
                msg_id = cast("int | str", _request_id(data))
                self._send_response(msg_id, error=answer.to_response_error())
                raise AnsweredInvalidParams(answer.message) from error.__cause__
            raise

    @lsp_method(types.TEXT_DOCUMENT_DID_CHANGE)
    def lsp_text_document__did_change(
        self, params: types.DidChangeTextDocumentParams
    ) -> Iterator[Any]:
        uri = params.text_document.uri
        if uri not in self.workspace.text_documents:
            logger.warning("didChange for %s, which was never opened: ignored", uri)
            return
        yield from super().lsp_text_document__did_change(params)


def _is_request(data: dict[str, Any]) -> bool:
    return "id" in data and "method" in data and "error" not in data


def _request_id(data: dict[str, Any]) -> int | str | None:
    """The id to answer: JSON-RPC answers a request whose id it cannot read with a null id."""
    msg_id = data.get("id")
    return msg_id if isinstance(msg_id, (int, str)) and not isinstance(msg_id, bool) else None


def _invalid_params(error: JsonRpcException) -> JsonRpcException:
    """InvalidParams naming each field that did not fit (`position: required field missing`)."""
    cause = error.__cause__
    if not isinstance(cause, ClassValidationError):
        return error
    fields = "; ".join(transform_error(cause, path="$"))
    return JsonRpcInvalidParams(f"Invalid Params: {fields}")


__all__ = ["AnsweredInvalidParams", "BehProtocol"]
