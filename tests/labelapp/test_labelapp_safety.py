"""The app serves its recording and label file and nothing else, and shows text as text.

Requests are sent byte for byte (http.client does not normalise ``..`` or ``%2e``), to the
real server in a subprocess."""

from __future__ import annotations

import http.client
import ipaddress
import json
import socket

import pytest
from eval_recording import write_recording
from labelapp_browser import CHROMIUM, Labeller, Server, browser_page


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("safety")
    rec = write_recording(root / "rec.mcap", frames=3, labelled=False)
    (root / "secret.txt").write_text("not for the page")
    s = Server(rec, root / "hand.jsonl", "--no-proposals")
    yield s
    s.stop()


def request(
    server: Server,
    method: str,
    path: str,
    body: str | None = None,
    headers: dict[str, str] | None = None,
) -> tuple[int, bytes, dict[str, str]]:
    conn = http.client.HTTPConnection(server.host, server.port, timeout=30)
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        all_headers = {"Host": f"{server.host}:{server.port}", **(headers or {})}
        if body is not None:
            all_headers["Content-Length"] = str(len(body.encode()))
        for k, v in all_headers.items():
            conn.putheader(k, v)
        conn.endheaders(body.encode() if body is not None else None)
        r = conn.getresponse()
        return r.status, r.read(), {k.lower(): v for k, v in r.getheaders()}
    finally:
        conn.close()


def test_the_page_and_its_files_are_served(server: Server) -> None:
    status, body, headers = request(server, "GET", "/")
    assert status == 200 and b"/static/app.js" in body
    assert "script-src 'self'" in headers["content-security-policy"]
    for name in ("app.js", "app.css"):
        assert request(server, "GET", f"/static/{name}")[0] == 200
    status, body, _ = request(server, "GET", "/api/frames/2")
    assert status == 200 and json.loads(body)["index"] == 2


@pytest.mark.parametrize(
    "path",
    [
        "/static/../../etc/passwd",
        "/static/..%2f..%2fetc%2fpasswd",
        "/static/%2e%2e/%2e%2e/etc/passwd",
        "/static/%2e%2e%2fsecret.txt",
        "/static//etc/passwd",
        "/static/index.html/../../secret.txt",
        "/etc/passwd",
        "//etc/passwd",
        "/secret.txt",
        "/rec.mcap",
        "/hand.jsonl",
        "/static/labelling.py",
        "/api/frames/3",
        "/api/frames/-1",
        "/api/frames/99999999999999999999/image.png",
        "/api/frames/..%2f..%2fetc%2fpasswd",
        "/api/frames/%2e%2e/image.png",
        "/api/frames/1.0",
    ],
)
def test_nothing_outside_is_served(server: Server, path: str) -> None:
    status, body, _ = request(server, "GET", path)
    assert status in (400, 404), (path, status)
    assert b"root:" not in body and b"not for the page" not in body


def test_other_hosts_and_plain_forms_are_refused(server: Server) -> None:
    # DNS rebinding: a page of another site resolving to 127.0.0.1 names its own host
    assert request(server, "GET", "/api/session", headers={"Host": "evil.example"})[0] == 400
    form = "revision=none&labelled=true"
    status, _, _ = request(
        server,
        "PUT",
        "/api/frames/0/labels",
        form,
        {"Content-Type": "application/x-www-form-urlencoded"},
    )
    assert status == 415


def test_bad_labels_are_refused_with_a_reason(server: Server) -> None:
    bad = json.dumps({"revision": "none", "doors": [{"id": "d", "state": "halfway"}]})
    status, body, _ = request(
        server, "PUT", "/api/frames/0/labels", bad, {"Content-Type": "application/json"}
    )
    assert status == 400 and "state" in json.loads(body)["error"]


@pytest.mark.skipif(not CHROMIUM.exists(), reason=f"no Chromium at {CHROMIUM}")
def test_script_in_a_label_is_shown_as_text(server: Server) -> None:
    evil = "<script>window.pwned=1</script><img src=x onerror=window.pwned=2>"
    door = {
        "id": evil,
        "post_segment": [[250.0, 210.0, 290.0, 240.0], None],
        "post_visible": [True, False],
        "lintel_segment": None,
        "lintel_visible": False,
    }
    body = json.dumps({"revision": "none", "labelled": True, "doors": [door]})
    status, answer, _ = request(
        server, "PUT", "/api/frames/1/labels", body, {"Content-Type": "application/json"}
    )
    assert status == 200, answer
    with browser_page() as page:
        lab = Labeller(page, server.url)
        lab.key("ArrowRight")
        assert lab.frame == 1
        assert page.locator("#doors input").input_value() == evil
        assert page.evaluate("() => window.pwned") is None
        assert page.locator("#doors script, #doors img, #proposals img").count() == 0
        assert page.errors == []  # type: ignore[attr-defined]


def test_a_stale_page_is_refused(server: Server) -> None:
    headers = {"Content-Type": "application/json"}
    first = json.dumps({"revision": "none", "labelled": True, "doors": []})
    status, body, _ = request(server, "PUT", "/api/frames/2/labels", first, headers)
    assert status == 200
    revision = json.loads(body)["revision"]
    # a second page still holding "none" (it loaded the frame before the first saved)
    stale = json.dumps({"revision": "none", "labelled": False})
    status, body, _ = request(server, "PUT", "/api/frames/2/labels", stale, headers)
    assert status == 409 and "another page" in json.loads(body)["error"]
    status, body, _ = request(server, "GET", "/api/frames/2")
    assert json.loads(body)["labelled"] is True and json.loads(body)["revision"] == revision


def test_the_server_listens_on_loopback_only(server: Server) -> None:
    assert server.host == "127.0.0.1"
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect(("10.255.255.255", 1))  # no packet is sent: this only picks a route
        address = probe.getsockname()[0]
    except OSError:
        address = "127.0.0.1"
    finally:
        probe.close()
    if ipaddress.ip_address(address).is_loopback:
        pytest.skip("this machine has no address but loopback to try")
    with pytest.raises(OSError), socket.create_connection((address, server.port), timeout=5):
        pass
