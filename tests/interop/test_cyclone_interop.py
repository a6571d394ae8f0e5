#!/usr/bin/env python3
"""A second DDS vendor sees and reads a coop-dds run (docs/dynamic_types.md, Other vendors).

Starts the decentralized case in real time over udp_loopback, with a domain and topic prefix of
its own, and runs cyclone_probe (Eclipse Cyclone DDS, loopback only) beside it. Every topic the
run's nodes publish must be discovered as a publication (and, where a node reads it, a
subscription), with its type name and the reliability, deadline and latency budget
profiles/coop.xml gives it, and the probe must read a state sample from the simulator.

    test_cyclone_interop.py COOP_BINARY CYCLONE_PROBE DOMAIN
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROFILE_SET = "udp_loopback"
AGENTS = 3  # scenarios/decentralized.yaml
# Its chain: agent 2 hears agent 1 and agent 3 hears agent 2, so no node subscribes to agent 3's
# reference (the recorder has every command from the plant status).
UNHEARD = {"agent_3/reference"}
NS = {"p": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}

def run_topics(coop, prefix):
    """The topics a decentralized run publishes, from the topology table (`coop topics`): each
    name, with its IDL type and whether a node of the run subscribes to it."""
    table = subprocess.run([coop, "topics"], stdout=subprocess.PIPE, text=True,
                           check=True).stdout
    topics = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) != 4 or not cells[0].startswith("`coop/"):
            continue
        name, subscribed = cells[0].strip("`")[len("coop/"):], cells[3] != "(monitoring)"
        idl_type = "coop::msg::" + cells[1].split("`")[1]
        for i in range(1, AGENTS + 1) if "agent_i/" in name else [None]:
            topic = name.replace("agent_i/", "agent_%d/" % i) if i else name
            topics["%s/%s" % (prefix, topic)] = (idl_type, subscribed and topic not in UNHEARD)
    return topics


def seconds_of(duration):
    if duration is None:
        return -1.0  # infinite
    sec = duration.find("p:sec", NS)
    nanosec = duration.find("p:nanosec", NS)
    return float(sec.text if sec is not None else 0) + 1e-9 * float(
        nanosec.text if nanosec is not None else 0)


def writer_qos(kind):
    """Reliability, deadline and latency budget of the set's writer profile for `kind`."""
    root = ET.parse(os.path.join(ROOT, "profiles/coop.xml")).getroot()
    profiles = {p.get("profile_name"): p for p in root.findall("p:data_writer", NS)}
    profile = profiles.get("%s.%s.writer" % (PROFILE_SET, kind),
                           profiles["%s.writer" % PROFILE_SET])
    qos = profile.find("p:qos", NS)
    reliability = qos.find("p:reliability/p:kind", NS)
    reliable = reliability is not None and reliability.text == "RELIABLE"
    deadline = qos.find("p:deadline/p:period", NS)
    budget = qos.find("p:latencyBudget/p:duration", NS)
    return ("reliable" if reliable else "best_effort", seconds_of(deadline),
            seconds_of(budget) if budget is not None else 0.0)


class CycloneSeesTheRun(unittest.TestCase):
    def test_every_topic_is_discovered_with_its_qos_and_a_state_is_read(self):
        coop, probe, domain = sys.argv[1], sys.argv[2], sys.argv[3]
        prefix = "cyclone_interop_%d" % os.getpid()
        out = tempfile.mkdtemp(prefix="cyclone_interop_")
        run = subprocess.Popen(
            [coop, "launch", os.path.join(ROOT, "scenarios/decentralized.yaml"), "--mode",
             "realtime", "--profile", PROFILE_SET, "--set", "timing.duration_s=6", "--domain",
             domain, "--topic-prefix", prefix, "--out", out],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            seen = subprocess.run(
                [probe, "--domain", domain, "--prefix", prefix + "/", "--seconds", "6",
                 "--state", prefix + "/agent_1/state"],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        finally:
            log = run.communicate(timeout=120)[0]
        self.assertEqual(run.returncode, 0, log[-3000:])
        self.assertEqual(seen.returncode, 0, seen.stdout[-3000:])
        lines = [json.loads(line) for line in seen.stdout.splitlines() if line.startswith("{")]
        endpoints = [e for e in lines if "kind" in e]
        end = lines[-1]
        topics = run_topics(coop, prefix)
        for topic, (idl_type, subscribed) in topics.items():
            kind = topic.rsplit("/", 1)[1]
            reliability, deadline_s, budget_s = writer_qos(kind)
            publications = [e for e in endpoints
                            if e["topic"] == topic and e["kind"] == "publication"]
            subscriptions = [e for e in endpoints
                             if e["topic"] == topic and e["kind"] == "subscription"]
            self.assertTrue(publications, "%s: no publication seen\n%s" % (topic, seen.stdout))
            if subscribed:
                self.assertTrue(subscriptions, "%s: no subscription seen" % topic)
            for e in publications:
                self.assertEqual(e["type"], idl_type, e)
                self.assertEqual(e["reliability"], reliability, e)
                self.assertAlmostEqual(e["deadline_s"], deadline_s, places=6, msg=str(e))
                self.assertAlmostEqual(e["latency_budget_s"], budget_s, places=6, msg=str(e))
        self.assertGreaterEqual(end["state_step"], 0, "no state sample read\n" + seen.stdout)
        print("cyclone_probe: %d endpoints of %d topics; read agent 1's state of step %d" %
              (len(endpoints), len(topics), end["state_step"]))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
