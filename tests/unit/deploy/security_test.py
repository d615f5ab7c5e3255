#!/usr/bin/python3
"""deploy/security/shoal_security.py: the grants give each identity exactly its process's
topics (docs/security.md), and the made folder holds valid, owner-only, CA-signed documents.

    /usr/bin/python3 tests/unit/deploy/security_test.py
"""
import json
import os
import stat
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(ROOT, "deploy", "security"))

import shoal_security  # noqa: E402

VEHICLES = 4


def allowed(identity, direction, topic, partition):
    """Whether the identity's grant lets it publish/subscribe topic in partition ("" default)."""
    for topics, partitions in shoal_security.grants(identity, VEHICLES)[direction]:
        if topic not in topics:
            continue
        if partitions is None and partition == "":
            return True
        if partitions is not None and partition in partitions:
            return True
    return False


def who(direction, topic, partition=""):
    return sorted(i for i in shoal_security.identities(VEHICLES) if allowed(i, direction, topic, partition))


class GrantsTest(unittest.TestCase):
    def test_only_the_real_producer_may_write_each_lockstep_sample(self):
        self.assertEqual(who("publish", "shoal_GroundTruth"), ["physics"])
        self.assertEqual(who("publish", "shoal_Tick"), ["physics"])
        self.assertEqual(who("publish", "shoal_SensorFrame", "to-3"), ["physics"])
        self.assertEqual(who("publish", "shoal_RosvSensors", "to-0"), ["physics"])
        self.assertEqual(who("publish", "shoal_ModemDeliveries", "to-2"), ["comms"])
        self.assertEqual(who("publish", "shoal_ProcessExit"), ["launcher"])
        self.assertEqual(who("publish", "shoal_FaultCommand"), ["fault"])

    def test_a_vehicle_writes_its_own_agent_output_only(self):
        for i in range(VEHICLES):
            for p in range(VEHICLES + 1):
                for topic in ("shoal_AgentOutput", "shoal_ModemTransmission"):
                    self.assertEqual(allowed(f"v{i}", "publish", topic, f"from-{p}"), p == i + 1, (i, p, topic))
            # and nothing in the default partition, where nobody reads it
            self.assertFalse(allowed(f"v{i}", "publish", "shoal_AgentOutput", ""))
        self.assertEqual(who("publish", "shoal_AgentOutput", "from-0"), ["rosv"])

    def test_a_vehicle_reads_its_own_sensors_and_deliveries_only_and_never_the_truth(self):
        for i in range(VEHICLES):
            for p in range(VEHICLES + 1):
                self.assertEqual(allowed(f"v{i}", "subscribe", "shoal_SensorFrame", f"to-{p}"), p == i + 1)
                self.assertEqual(allowed(f"v{i}", "subscribe", "shoal_ModemDeliveries", f"to-{p}"), p == i + 1)
        self.assertEqual(who("subscribe", "shoal_GroundTruth"), ["comms"])

    def test_each_process_may_say_ready_as_itself_only(self):
        claims = {"launcher": "ready/launcher/none/launcher", "physics": "ready/physics/none/physics",
                  "comms": "ready/comms/none/comms", "rosv": "ready/rosv/0/rosv",
                  **{f"v{i}": f"ready/vehicle/{i + 1}/v{i}" for i in range(VEHICLES)}}
        for identity, claim in claims.items():
            self.assertEqual(who("publish", "shoal_Ready", claim), [identity])
        # no Ready in the default partition, nor the pattern as a writer's partition
        self.assertEqual(who("publish", "shoal_Ready"), [])
        self.assertEqual(who("publish", "shoal_Ready", "ready/*"), [])
        # a vehicle's identity cannot claim another producer id under its own name
        self.assertEqual(who("publish", "shoal_Ready", "ready/vehicle/1/v1"), [])
        self.assertEqual(who("subscribe", "shoal_Ready", "ready/*"),
                         sorted(["physics", "comms", "rosv"] + [f"v{i}" for i in range(VEHICLES)]))

    def test_the_monitor_may_only_read_the_monitoring_publication(self):
        grant = shoal_security.grants("monitor", VEHICLES)
        self.assertEqual(grant["publish"], [])
        self.assertEqual(grant["subscribe"], [(["shoal_Monitor"], ["monitor"])])

    def test_the_readers_of_every_producer_use_the_pattern(self):
        self.assertTrue(allowed("physics", "subscribe", "shoal_AgentOutput", "from-*"))
        self.assertTrue(allowed("comms", "subscribe", "shoal_ModemTransmission", "from-*"))
        self.assertFalse(allowed("physics", "subscribe", "shoal_ModemTransmission", "from-*"))

    def test_an_unknown_identity_is_refused(self):
        with self.assertRaises(ValueError):
            shoal_security.grants("v4", VEHICLES)  # only v0 .. v3
        with self.assertRaises(ValueError):
            shoal_security.grants("intruder", VEHICLES)


class MakeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.security = shoal_security.make(cls.tmp.name, domain=17, vehicles=2, days=2)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def openssl(self, *args):
        return subprocess.run(["openssl", *args], capture_output=True, text=True)

    def test_every_identity_has_its_files_owner_only(self):
        for name in shoal_security.identities(2):
            for file in ("ca.pem", "identity.pem", "identity_key.pem", "governance.p7s", "permissions.p7s"):
                path = os.path.join(self.security, name, file)
                self.assertTrue(os.path.isfile(path), path)
        for root, dirs, files in os.walk(self.security):
            for entry in dirs + files:
                mode = stat.S_IMODE(os.stat(os.path.join(root, entry)).st_mode)
                self.assertEqual(mode & 0o077, 0, os.path.join(root, entry))

    def test_certificates_and_documents_verify_against_the_run_ca(self):
        ca = os.path.join(self.security, "ca.pem")
        for name in ("physics", "v1", "monitor"):
            folder = os.path.join(self.security, name)
            result = self.openssl("verify", "-CAfile", ca, os.path.join(folder, "identity.pem"))
            self.assertEqual(result.returncode, 0, result.stderr)
            for doc in ("permissions.p7s", "governance.p7s"):
                result = self.openssl("smime", "-verify", "-in", os.path.join(folder, doc), "-CAfile", ca)
                self.assertEqual(result.returncode, 0, result.stderr)

    def test_a_permissions_subject_is_its_certificate_subject(self):
        identities = json.load(open(os.path.join(self.security, "identities.json")))["identities"]
        for name in ("physics", "v0"):
            folder = os.path.join(self.security, name)
            subject = self.openssl("x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in",
                                   os.path.join(folder, "identity.pem")).stdout.strip().removeprefix("subject=")
            self.assertEqual(identities[name]["subject"], subject)
            self.assertIn(f"<subject_name>{subject}</subject_name>", open(os.path.join(folder, "permissions.xml")).read())
            self.assertIn("<domains><id>17</id></domains>", open(os.path.join(folder, "permissions.xml")).read())

    def test_a_second_make_is_refused(self):
        with self.assertRaises(SystemExit):
            shoal_security.make(self.tmp.name, domain=17, vehicles=2, days=2)


if __name__ == "__main__":
    unittest.main()
