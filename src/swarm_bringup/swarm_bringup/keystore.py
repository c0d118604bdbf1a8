"""keystore: a DDS Security keystore in the SROS2 layout for a mission's graph, made with the
openssl command line (no sros2 on PyPI), and its check.

  keystore create KS --mission config/missions/default.yaml [--hosts 2 --planners 2] [--days 365]
  keystore check KS --mission ... [--hosts 2 --planners 2]

Layout (what rcl's ROS_SECURITY_KEYSTORE and `--enclave /NAME` read):
  KS/public/{identity_ca,permissions_ca}.cert.pem   the two CAs (ECDSA P-256)
  KS/private/{identity_ca,permissions_ca}.key.pem   their keys (0600, in a 0700 directory)
  KS/enclaves/governance.{xml,p7s}                  Enforce: no unauthenticated participant,
                                                    discovery, liveliness and data encrypted
  KS/enclaves/NAME/  cert.pem key.pem identity_ca.cert.pem permissions_ca.cert.pem
                     governance.p7s permissions.{xml,p7s}
One enclave per process of the graph, its permissions the least-privilege grants of
security.graph_grants. On a ROS 2 system, `ros2 security create_keystore` and
`create_enclave` make the same layout (with sros2's wider default permissions)."""
import argparse
import datetime
import filecmp
import os
import shutil
import subprocess
import sys
import tempfile
from xml.sax.saxutils import escape

from swarm_contracts.exits import EXIT_BAD_INPUT, EXIT_OK

from .security import GraphShape, graph_grants

DOMAINS = (0, 230)                      # every domain Cyclone DDS takes (the launcher leases one at start)
ENCLAVE_FILES = ("cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                 "governance.p7s", "permissions.p7s")
CA_NAMES = ("identity_ca", "permissions_ca")


class KeystoreError(RuntimeError):
    pass


def _openssl(*args, stdin=None):
    try:
        done = subprocess.run(["openssl", *args], input=stdin, capture_output=True, text=True, check=False)
    except FileNotFoundError:
        raise KeystoreError("openssl not found: install it (Debian: apt-get install openssl)") from None
    if done.returncode != 0:
        raise KeystoreError(f"openssl {args[0]} failed: {done.stderr.strip() or done.stdout.strip()}")
    return done.stdout


def _private_dir(path):
    os.makedirs(path, mode=0o700, exist_ok=True)
    os.chmod(path, 0o700)


def _new_key(path):
    """An ECDSA P-256 private key, mode 0600 from its creation."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.close(fd)
    os.chmod(path, 0o600)
    key = _openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256")
    with open(path, "w") as handle:
        handle.write(key)


def _stamp(when: datetime.datetime) -> str:
    return when.strftime("%Y%m%d%H%M%SZ")


def create_ca(keystore, which, days, common_name=None):
    """public/<which>.cert.pem and private/<which>.key.pem: a self-signed CA whose keyUsage
    includes digitalSignature (PKCS7_verify refuses a signer without it)."""
    key = os.path.join(keystore, "private", f"{which}.key.pem")
    cert = os.path.join(keystore, "public", f"{which}.cert.pem")
    _new_key(key)
    _openssl("req", "-x509", "-new", "-key", key, "-sha256", "-days", str(days),
             "-subj", f"/CN={common_name or 'swarm ' + which.replace('_', ' ')}",
             "-addext", "basicConstraints=critical,CA:true",
             "-addext", "keyUsage=critical,keyCertSign,cRLSign,digitalSignature", "-out", cert)
    return cert, key


def sign_certificate(csr, ca_cert, ca_key, out, not_before, not_after):
    """`csr` signed by the CA with the given validity period (openssl ca: x509 -req takes no dates)."""
    with tempfile.TemporaryDirectory() as work:
        open(os.path.join(work, "index.txt"), "w").close()
        config = os.path.join(work, "ca.cnf")
        with open(config, "w") as handle:
            handle.write(f"""[ca]
default_ca = enclave_ca
[enclave_ca]
database = {work}/index.txt
new_certs_dir = {work}
rand_serial = yes
default_md = sha256
policy = any_subject
unique_subject = no
copy_extensions = none
x509_extensions = enclave_cert
[any_subject]
commonName = supplied
[enclave_cert]
basicConstraints = critical,CA:false
keyUsage = critical,digitalSignature,keyEncipherment,keyAgreement
""")
        _openssl("ca", "-batch", "-config", config, "-cert", ca_cert, "-keyfile", ca_key, "-in", csr,
                 "-out", out, "-notext", "-startdate", _stamp(not_before), "-enddate", _stamp(not_after))


def smime_sign(xml_path, ca_cert, ca_key, out):
    _openssl("smime", "-sign", "-text", "-in", xml_path, "-out", out, "-signer", ca_cert, "-inkey", ca_key)


def governance_xml():
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>{DOMAINS[0]}</min><max>{DOMAINS[1]}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def permissions_xml(name, grants, not_before, not_after):
    def rule(kind, names):
        inner = "".join(f"\n            <topic>{escape(n)}</topic>" for n in sorted(names))
        return f"""
        <{kind}>
          <topics>{inner}
          </topics>
        </{kind}>""" if names else ""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="/{escape(name)}">
      <subject_name>CN=/{escape(name)}</subject_name>
      <validity>
        <not_before>{not_before.strftime('%Y-%m-%dT%H:%M:%S')}</not_before>
        <not_after>{not_after.strftime('%Y-%m-%dT%H:%M:%S')}</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>{DOMAINS[0]}</min><max>{DOMAINS[1]}</max></id_range></domains>{
          rule('publish', grants.publish)}{rule('subscribe', grants.subscribe)}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def _ca(keystore, which):
    return (os.path.join(keystore, "public", f"{which}.cert.pem"),
            os.path.join(keystore, "private", f"{which}.key.pem"))


def create_enclave(keystore, name, grants, not_before=None, not_after=None, days=365):
    """KS/enclaves/NAME: a key, its certificate from the identity CA (validity not_before ..
    not_after, default now - 1 h .. now + days), the CAs, the governance and the permissions."""
    now = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    not_before = not_before or now - datetime.timedelta(hours=1)      # a little clock skew between hosts
    not_after = not_after or now + datetime.timedelta(days=days)
    enclaves = os.path.join(keystore, "enclaves")
    where = os.path.join(enclaves, name)
    _private_dir(where)
    key = os.path.join(where, "key.pem")
    _new_key(key)
    csr = os.path.join(where, "req.csr")
    _openssl("req", "-new", "-key", key, "-subj", rf"/CN=\/{name}", "-out", csr)
    sign_certificate(csr, *_ca(keystore, "identity_ca"), os.path.join(where, "cert.pem"), not_before, not_after)
    os.remove(csr)
    for which in CA_NAMES:
        shutil.copyfile(_ca(keystore, which)[0], os.path.join(where, f"{which}.cert.pem"))
    shutil.copyfile(os.path.join(enclaves, "governance.p7s"), os.path.join(where, "governance.p7s"))
    xml = os.path.join(where, "permissions.xml")
    with open(xml, "w") as handle:
        handle.write(permissions_xml(name, grants, not_before, not_after))
    smime_sign(xml, *_ca(keystore, "permissions_ca"), os.path.join(where, "permissions.p7s"))
    return where


def create_keystore(keystore, grants: dict, days=365):
    """A new keystore with both CAs, the governance and one enclave per entry of `grants`."""
    if os.path.exists(os.path.join(keystore, "public")):
        raise KeystoreError(f"{keystore}: a keystore is already there (remove it, or use another path)")
    _private_dir(keystore)
    _private_dir(os.path.join(keystore, "private"))
    os.makedirs(os.path.join(keystore, "public"), exist_ok=True)
    os.makedirs(os.path.join(keystore, "enclaves"), exist_ok=True)
    for which in CA_NAMES:
        create_ca(keystore, which, days)
    xml = os.path.join(keystore, "enclaves", "governance.xml")
    with open(xml, "w") as handle:
        handle.write(governance_xml())
    smime_sign(xml, *_ca(keystore, "permissions_ca"), os.path.join(keystore, "enclaves", "governance.p7s"))
    for name, g in grants.items():
        create_enclave(keystore, name, g, days=days)


def _verify(args, path, what):
    try:
        _openssl(*args)
    except KeystoreError as exc:
        raise KeystoreError(f"{path}: {what}: {str(exc).split(': ', 1)[-1]}") from None


def check_enclave(keystore, name):
    """Refuse (KeystoreError naming the file) an enclave whose files are missing or open to
    others, whose certificate is not from the keystore's identity CA or not valid now, or whose
    governance or permissions are not signed by its permissions CA."""
    where = os.path.join(keystore, "enclaves", name)
    for f in ENCLAVE_FILES:
        if not os.path.isfile(os.path.join(where, f)):
            raise KeystoreError(f"{os.path.join(where, f)}: missing (enclave /{name} of keystore {keystore})")
    key = os.path.join(where, "key.pem")
    if os.stat(key).st_mode & 0o077:
        raise KeystoreError(f"{key}: private key readable by others (mode {os.stat(key).st_mode & 0o777:o}; "
                            "expected 600)")
    identity_ca, permissions_ca = (os.path.join(keystore, "public", f"{w}.cert.pem") for w in CA_NAMES)
    for which, ca in zip(CA_NAMES, (identity_ca, permissions_ca)):
        mine = os.path.join(where, f"{which}.cert.pem")
        if not filecmp.cmp(mine, ca, shallow=False):
            raise KeystoreError(f"{mine}: not the keystore's {which.replace('_', ' ')} ({ca})")
    cert = os.path.join(where, "cert.pem")
    _verify(["verify", "-CAfile", identity_ca, cert], cert, "not a valid certificate of the identity CA")
    for signed in ("governance.p7s", "permissions.p7s"):
        path = os.path.join(where, signed)
        _verify(["smime", "-verify", "-text", "-in", path, "-CAfile", permissions_ca, "-out", os.devnull],
                path, "not signed by the permissions CA")


def check_keystore(keystore, names):
    if not os.path.isdir(os.path.join(keystore, "enclaves")):
        raise KeystoreError(f"{keystore}: not a keystore (no enclaves/; make one with `keystore create`)")
    for name in names:
        check_enclave(keystore, name)


def mission_shape(mission_file, hosts, planners) -> GraphShape:
    """The graph a mission file flies: its UAVs over `hosts` agent hosts, `planners` planners."""
    from router.mission import MissionError, load_mission
    try:
        mission = load_mission(mission_file, unplaced=True)
    except MissionError as exc:
        raise KeystoreError(str(exc)) from None
    return GraphShape(sum(mission.subswarm_uavs), hosts, planners, mission.adaptive.allocation == "consensus")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=["create", "check"])
    parser.add_argument("keystore")
    parser.add_argument("--mission", default="config/missions/default.yaml", help="the mission file the graph flies")
    parser.add_argument("--hosts", type=int, default=2, help="agent host processes (as the launcher's --hosts)")
    parser.add_argument("--planners", type=int, default=2, help="planner processes (as the launcher's --planners)")
    parser.add_argument("--days", type=int, default=365, help="validity of the CAs and certificates")
    args = parser.parse_args(argv)
    try:
        grants = graph_grants(mission_shape(args.mission, args.hosts, args.planners))
        if args.command == "create":
            create_keystore(args.keystore, grants, args.days)
            print(f"keystore: {args.keystore}: {len(grants)} enclaves ({', '.join(grants)}), valid {args.days} days")
        check_keystore(args.keystore, grants)
        print(f"keystore: {args.keystore}: every enclave checked (CAs, certificates, signatures)")
    except KeystoreError as exc:
        print(f"keystore: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
