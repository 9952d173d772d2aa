"""skein-pki (common/tools/skein-pki) and the launcher's use of it: a CA, one certificate per
identity, governance and permissions files that openssl verifies against the CA, each identity
allowed to publish only what it writes and only in its own partition; re-runs add what is missing
and replace nothing; the launcher makes the PKI of a run on first use."""
import base64
import hashlib
import os
import subprocess

import pytest

from skein_launch import SwarmOptions, pki, run_swarm

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
SCRIPT = os.path.join(REPO, "common", "tools", "skein-pki")
TOOL = "skein_tool_892700"  # skein-pki's TOOL_ID
FIXED = ("skein_netem", "skein_ground", "skein_netem_ctl", "skein_observer", TOOL)
# Agents whose GUID prefix the tool identity's must be below (the launcher's default swarms and more).
PREFIX_AGENTS = 256
TIMEOUT_S = 300


def run_pki(directory, *args):
    return subprocess.run([SCRIPT, "--dir", str(directory), "--quiet", *args], capture_output=True, text=True,
                          timeout=TIMEOUT_S, check=False)


def verify(ca, signed):
    """The content of an S/MIME file, verified against the CA (as Fast DDS's PKCS7_verify does)."""
    p = subprocess.run(["openssl", "smime", "-verify", "-in", signed, "-CAfile", ca, "-text"],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    return p.stdout


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    d = tmp_path_factory.mktemp("pki") / "pki"
    p = run_pki(d, "--agents", "3")
    assert p.returncode == 0, p.stderr
    return d


def test_every_identity_has_a_certificate_of_the_ca_and_signed_permissions(made):
    ca = str(made / "ca.pem")
    assert "<allow_unauthenticated_participants>false" in verify(ca, str(made / "governance.p7s"))
    for identity in FIXED + ("skein_agent_1", "skein_agent_2", "skein_agent_3"):
        d = made / identity
        p = subprocess.run(["openssl", "verify", "-CAfile", ca, str(d / "cert.pem")], capture_output=True,
                           text=True, check=False)
        assert p.returncode == 0, p.stdout + p.stderr
        subject = subprocess.run(["openssl", "x509", "-in", str(d / "cert.pem"), "-noout", "-subject", "-nameopt",
                                  "RFC2253"], capture_output=True, text=True, check=True).stdout
        assert f"CN={identity},O=skein" in subject
        assert f"<subject_name>CN={identity},O=skein</subject_name>" in verify(ca, str(d / "permissions.p7s"))
        assert oct(os.stat(d / "key.pem").st_mode & 0o777) == "0o600"
    assert not (made / "skein_agent_4").exists()


def publishes(made, identity):
    text = read(made / identity / "permissions.xml")
    pub = text.split("<publish>")[1].split("</publish>")[0] if "<publish>" in text else ""
    return pub


def test_each_identity_publishes_only_its_topics_in_its_own_partition(made):
    agent = publishes(made, "skein_agent_2")
    # Its own state topic, no other agent's (no wildcard).
    assert "<topic>skein/state/2</topic>" in agent and agent.count("<topic>") == 1, agent
    assert "<partition>skein_agent_2</partition>" in agent and "*" not in agent
    assert "skein/mission" in publishes(made, "skein_ground")
    assert "skein/netem_change" in publishes(made, "skein_ground")
    assert "skein/netem_change" in publishes(made, "skein_netem_ctl")
    netem = publishes(made, "skein_netem")
    for topic in ("link_sample", "link_status", "clock", "netem_config"):
        assert f"skein/{topic}" in netem
    assert "skein/state" not in netem and "skein/mission" not in netem
    for reader in ("skein_observer", TOOL):
        assert publishes(made, reader) == ""
        assert "<topic>*</topic>" in read(made / reader / "permissions.xml")


def der_item(data, at):
    """(start of the content, end) of the DER item at `at`."""
    length, start = data[at + 1], at + 2
    if length & 0x80:
        n = length & 0x7F
        length, start = int.from_bytes(data[start:start + n], "big"), start + n
    return start, start + length


def guid_prefix_head(cert_pem):
    """The first 6 bytes of the GUID prefix DDS Security derives from a certificate: a 1 bit, then
    47 bits of SHA-256 over the subject's DER (Fast DDS's PKIDH, as the spec says)."""
    with open(cert_pem, encoding="ascii") as f:
        der = base64.b64decode("".join(line for line in f if not line.startswith("-----")))
    tbs_start, tbs_end = der_item(der, der_item(der, 0)[0])
    fields, at = [], tbs_start
    while at < tbs_end:
        fields.append(at)
        at = der_item(der, at)[1]
    if der[fields[0]] == 0xA0:  # the explicit version
        fields = fields[1:]
    subject = der[fields[4]:der_item(der, fields[4])[1]]  # serial, signature, issuer, validity, subject
    md = hashlib.sha256(subject).digest()
    return bytes([0x80 | md[0] >> 1]) + bytes((md[k] << 7 & 0xFF) | md[k + 1] >> 1 for k in range(5))


def test_the_tool_identity_starts_every_handshake_with_a_skein_identity(tmp_path):
    """The smaller GUID prefix starts the handshake; the tool's must be below every skein identity's
    (common/tools/skein-pki, TOOL_ID: Fast DDS 2.9 cannot start one with Cyclone DDS)."""
    d = tmp_path / "pki"
    p = run_pki(d, "--agents", str(PREFIX_AGENTS))
    assert p.returncode == 0, p.stderr
    tool = guid_prefix_head(d / TOOL / "cert.pem")
    assert tool.hex() == "80000177bcbb", "the prefix skein-pki's comment gives"
    others = [i for i in os.listdir(d) if (d / i / "cert.pem").exists() and i != TOOL]
    assert len(others) == PREFIX_AGENTS + len(FIXED) - 1
    for identity in others:
        assert guid_prefix_head(d / identity / "cert.pem") > tool, identity


def test_rerunning_adds_agents_and_replaces_nothing(made):
    before = {p: read(made / p) for p in ("ca.pem", "ca.key", "skein_agent_1/cert.pem", "skein_agent_1/key.pem",
                                          "governance.p7s", "skein_agent_1/permissions.p7s")}
    p = run_pki(made, "--agents", "5")
    assert p.returncode == 0, p.stderr
    assert {path: read(made / path) for path in before} == before
    assert verify(str(made / "ca.pem"), str(made / "skein_agent_5" / "permissions.p7s"))


def test_bad_arguments_are_refused(tmp_path):
    p = run_pki(tmp_path / "x", "--agents", "zero")
    assert p.returncode == 2 and "--agents" in p.stderr
    assert not (tmp_path / "x").exists()


def test_the_launcher_makes_the_pki_on_first_use(fake_build, scenario, tmp_path, monkeypatch):
    target = tmp_path / "fresh_pki"
    monkeypatch.setenv("SKEIN_PKI_DIR", str(target))
    result = run_swarm(SwarmOptions(config=scenario, build=fake_build, out=str(tmp_path / "run")), log=lambda m: None)
    assert result.ok
    for identity in FIXED + ("skein_agent_1", "skein_agent_2", "skein_agent_3"):
        assert (target / identity / "permissions.p7s").exists(), identity


def test_security_off_makes_no_pki_and_warns(fake_build, scenario, tmp_path, monkeypatch):
    target = tmp_path / "no_pki"
    monkeypatch.setenv("SKEIN_PKI_DIR", str(target))
    qos = tmp_path / "qos.yaml"
    qos.write_text("domain_id: 42\nsecurity: off\n")
    said = []
    result = run_swarm(SwarmOptions(config=scenario, build=fake_build, qos=str(qos), out=str(tmp_path / "run")),
                       log=said.append)
    assert result.ok
    assert not target.exists()
    assert any("Security is OFF" in m for m in said), said


def test_the_pki_dir_of_a_qos_file_is_relative_to_it(tmp_path):
    qos = tmp_path / "qos.yaml"
    qos.write_text("security: {enabled: true, pki_dir: keys}\n")
    assert pki.security_of(str(qos)) == (True, str(tmp_path / "keys"))
