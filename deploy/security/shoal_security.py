#!/usr/bin/env python3
"""DDS Security for one shoal run (issue 16, docs/security.md).

    shoal_security.py RUN_DIR --domain N --vehicles N [--days D]

writes RUN_DIR/security/ (owner-only, 0700):
    ca.pem, ca_key.pem          the run's certificate authority: it signs every identity
                                certificate, the governance and every permissions document
    governance.p7s              the domain's rules: no unauthenticated participant, read and
                                write access control on every topic, discovery and data encrypted
    <identity>/                 one per process (and per tool): identity.pem, identity_key.pem,
                                permissions.p7s, and ca.pem and governance.p7s beside them, so a
                                process needs only its own folder (SHOAL_DDS_IDENTITY)
    identities.json             who is who: identity -> subject name and grants

The identities are the run's process names (physics, comms, rosv, v0 .. v<N-1>), `launcher`
(the `shoal` participant that says Ready first and writes ProcessExit), `monitor` (may read
the monitoring publication, nothing else) and `fault` (`shoal fault`: FaultCommand out,
FaultEvent in). Each gets exactly the topics and partitions docs/topics.md gives its process.
Every certificate and document is made with Debian's openssl; nothing here does cryptography.
"""
import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
from xml.sax.saxutils import escape

# DDS topic names (common/include/shoal/common/topics.hpp).
def topic(name):
    return "shoal_" + name

MONITOR_PARTITION = "monitor"


def receiver(producer):
    """The partition of one receiver's samples (lockstep_dds/barrier.hpp, receiver_partition)."""
    return f"to-{producer}"


def producer(p):
    """The partition of one producer's own samples (lockstep_dds/barrier.hpp, producer_partition)."""
    return f"from-{p}"

EVERY_PRODUCER = "from-*"  # the readers' pattern (kEveryProducerPartition)


def ready(role, producer_id, process):
    """The partition of one process's Ready: its whole claim (lockstep_dds/start_gate.hpp,
    ready_partition), so an identity may say Ready as itself only."""
    return f"ready/{role}/{'none' if producer_id is None else producer_id}/{process}"

EVERY_READY = "ready/*"  # the readers' pattern (kEveryReadyPartition)
READY_IN = ([topic("Ready")], [EVERY_READY])


def grants(identity, vehicles):
    """What an identity may publish and subscribe: a list of (topics, partitions) per direction.

    partitions None is the default partition only (the DDS Security rule for a criterion
    without <partitions>)."""
    def agent_out(role, p):
        # Its own Ready, AgentOutput and ModemTransmission only: each in its own partition.
        return [([topic("FaultEvent")], None),
                ([topic("Ready")], [ready(role, p, identity)]),
                ([topic("AgentOutput"), topic("ModemTransmission")], [producer(p)])]
    agent_in = [([topic("Tick")], None), READY_IN]
    if identity == "launcher":
        return {"publish": [([topic("Ready")], [ready("launcher", None, "launcher")]), ([topic("ProcessExit")], None)],
                "subscribe": []}
    if identity == "physics":
        return {
            "publish": [
                ([topic(t) for t in ("Tick", "GroundTruth", "FaultEvent")], None),
                ([topic("Ready")], [ready("physics", None, "physics")]),
                ([topic("SensorFrame")], [receiver(p) for p in range(1, vehicles + 1)]),
                ([topic("RosvSensors")], [receiver(0)]),
                (["shoal_Monitor"], [MONITOR_PARTITION]),
            ],
            "subscribe": [([topic(t) for t in ("ProcessExit", "FaultCommand", "FaultEvent")], None), READY_IN,
                          ([topic("AgentOutput")], [EVERY_PRODUCER])],
        }
    if identity == "comms":
        return {
            "publish": [
                ([topic("FaultEvent")], None),
                ([topic("Ready")], [ready("comms", None, "comms")]),
                ([topic("ModemDeliveries")], [receiver(p) for p in range(0, vehicles + 1)]),
            ],
            "subscribe": [([topic(t) for t in ("Tick", "GroundTruth", "FaultCommand")], None), READY_IN,
                          ([topic("AgentOutput"), topic("ModemTransmission")], [EVERY_PRODUCER])],
        }
    if identity == "rosv":
        return {"publish": agent_out("rosv", 0),
                "subscribe": agent_in + [([topic("RosvSensors"), topic("ModemDeliveries")], [receiver(0)])]}
    if identity.startswith("v") and identity[1:].isdigit() and int(identity[1:]) < vehicles:
        p = int(identity[1:]) + 1
        return {"publish": agent_out("vehicle", p),
                "subscribe": agent_in + [([topic("SensorFrame"), topic("ModemDeliveries")], [receiver(p)])]}
    if identity == "monitor":
        return {"publish": [], "subscribe": [(["shoal_Monitor"], [MONITOR_PARTITION])]}
    if identity == "fault":
        return {"publish": [([topic("FaultCommand")], None)], "subscribe": [([topic("FaultEvent")], None)]}
    raise ValueError(f"no such identity: {identity}")


def identities(vehicles):
    return ["launcher", "physics", "comms", "rosv"] + [f"v{i}" for i in range(vehicles)] + ["monitor", "fault"]


def governance_xml(domain):
    """One rule for the run's domain: only authenticated participants join, every topic is
    access-controlled for reading and writing, discovery and data are encrypted."""
    return f"""<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>{domain}</id></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>SIGN</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def _criteria(rules, indent):
    out = []
    for topics, partitions in rules:
        block = [f"{indent}<topics>"] + [f"{indent}  <topic>{escape(t)}</topic>" for t in topics] + [f"{indent}</topics>"]
        if partitions is not None:
            block += [f"{indent}<partitions>"] + [f"{indent}  <partition>{escape(p)}</partition>" for p in partitions] + [f"{indent}</partitions>"]
        out.append(block)
    return out


def permissions_xml(identity, subject, domain, vehicles, not_before, not_after):
    """The identity's grant: its topics on the run's domain, everything else denied."""
    g = grants(identity, vehicles)
    lines = [
        '<?xml version="1.0" encoding="utf-8"?>',
        '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">',
        "  <permissions>",
        f'    <grant name="{escape(identity)}">',
        f"      <subject_name>{escape(subject)}</subject_name>",
        "      <validity>",
        f"        <not_before>{not_before}</not_before>",
        f"        <not_after>{not_after}</not_after>",
        "      </validity>",
        "      <allow_rule>",
        f"        <domains><id>{domain}</id></domains>",
    ]
    for direction in ("publish", "subscribe"):
        for block in _criteria(g[direction], "          "):
            lines += [f"        <{direction}>"] + block + [f"        </{direction}>"]
    lines += ["      </allow_rule>", "      <default>DENY</default>", "    </grant>", "  </permissions>", "</dds>", ""]
    return "\n".join(lines)


def openssl(*args, cwd):
    result = subprocess.run(["openssl", *args], cwd=cwd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"shoal_security: openssl {' '.join(args)} failed: {result.stderr.strip()}")
    return result.stdout


def sign(document, signed, cwd):
    """S/MIME-signs a governance or permissions document with the run's CA (Cyclone's format)."""
    openssl("smime", "-sign", "-in", document, "-text", "-out", signed, "-signer", "ca.pem", "-inkey", "ca_key.pem", cwd=cwd)


def make(run_dir, domain, vehicles, days):
    out = os.path.join(run_dir, "security")
    if os.path.exists(out):
        sys.exit(f"shoal_security: {out} exists already; a run's identities are made once")
    # Made in a private temporary folder beside it, then renamed: no half-made identities.
    work = tempfile.mkdtemp(prefix=".security-", dir=run_dir)
    os.chmod(work, 0o700)
    os.umask(0o077)
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    not_before = (now - datetime.timedelta(hours=1)).strftime("%Y-%m-%dT%H:%M:%S")
    not_after = (now + datetime.timedelta(days=days)).strftime("%Y-%m-%dT%H:%M:%S")
    stamp = now.strftime("%Y%m%dT%H%M%SZ")
    openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout", "ca_key.pem", "-out", "ca.pem",
            "-days", str(days), "-subj", f"/O=shoal run {stamp}/CN=shoal run CA", cwd=work)
    with open(os.path.join(work, "governance.xml"), "w") as f:
        f.write(governance_xml(domain))
    sign("governance.xml", "governance.p7s", work)
    table = {}
    for name in identities(vehicles):
        os.mkdir(os.path.join(work, name))
        openssl("req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout", f"{name}/identity_key.pem",
                "-out", f"{name}/identity.csr", "-subj", f"/O=shoal run {stamp}/CN={name}", cwd=work)
        openssl("x509", "-req", "-in", f"{name}/identity.csr", "-CA", "ca.pem", "-CAkey", "ca_key.pem",
                "-CAcreateserial", "-days", str(days), "-out", f"{name}/identity.pem", cwd=work)
        os.remove(os.path.join(work, name, "identity.csr"))
        subject = openssl("x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in", f"{name}/identity.pem", cwd=work)
        subject = subject.strip().removeprefix("subject=")
        with open(os.path.join(work, name, "permissions.xml"), "w") as f:
            f.write(permissions_xml(name, subject, domain, vehicles, not_before, not_after))
        sign(f"{name}/permissions.xml", f"{name}/permissions.p7s", work)
        shutil.copy(os.path.join(work, "ca.pem"), os.path.join(work, name, "ca.pem"))
        shutil.copy(os.path.join(work, "governance.p7s"), os.path.join(work, name, "governance.p7s"))
        table[name] = {"subject": subject, **{d: [{"topics": t, "partitions": p} for t, p in r]
                                              for d, r in grants(name, vehicles).items()}}
    with open(os.path.join(work, "identities.json"), "w") as f:
        json.dump({"domain": domain, "vehicles": vehicles, "not_after": not_after, "identities": table}, f, indent=2)
    for leftover in ("ca.srl",):
        if os.path.exists(os.path.join(work, leftover)):
            os.remove(os.path.join(work, leftover))
    os.rename(work, out)
    return out


def main(argv):
    parser = argparse.ArgumentParser(description="DDS Security identities for one shoal run")
    parser.add_argument("run_dir")
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--vehicles", type=int, required=True)
    parser.add_argument("--days", type=int, default=30, help="validity of every certificate and grant")
    args = parser.parse_args(argv)
    if not 0 <= args.domain <= 232:
        sys.exit(f"shoal_security: --domain {args.domain}: must be 0..232")
    if not 1 <= args.vehicles <= 63:
        sys.exit(f"shoal_security: --vehicles {args.vehicles}: must be 1..63")
    if not os.path.isdir(args.run_dir):
        sys.exit(f"shoal_security: {args.run_dir}: not a directory")
    print(make(args.run_dir, args.domain, args.vehicles, args.days))


if __name__ == "__main__":
    main(sys.argv[1:])
