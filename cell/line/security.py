"""Who may talk to a line's OPC UA server, and how: the address rule, users and roles, certificates.

- **The address rule** (:func:`needs_security`): on a loopback address (127.0.0.0/8, ::1,
  ``localhost``) without a users file the server is a bench: no encryption, and anonymous sessions
  may call methods.  Any other address, or a users file, makes it a plant server: the only endpoint
  is ``Basic256Sha256`` with ``SignAndEncrypt``, users log in with a name and a password, and an
  anonymous session may read and browse but never call a method or write.
- **Users and roles** (:class:`UserFile`): a YAML file ``users: {NAME: {role: operator|viewer,
  password: HASH}}``.  An ``operator`` may command (call methods, write ``MachSpeed``); a
  ``viewer`` may only read.  Passwords are stored as scrypt hashes with a random salt
  (:func:`hash_password`), written by ``pickcell serve --users FILE --add-user NAME --role ROLE``.
- **Certificates** (:func:`make_certificate`): a self-signed application instance certificate for
  the server (RSA 2048, SHA-256, one year), made by ``pickcell serve --make-certificate``.
  ``--trust DIR`` makes the server accept only the client certificates in DIR.

The OPC UA side (asyncua's user manager and permission rules) is at the end of the module.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import os
import socket
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlparse

import yaml

from cell.errors import UserError

ROLES = ("operator", "viewer")
#: scrypt's cost parameters (n, r, p): about 50 ms and 16 MiB per check.
SCRYPT = (2 ** 14, 8, 1)
#: The server's application URI (also in its certificate).
APPLICATION_URI = "urn:pickcell:server"


def endpoint_host(url: str) -> str:
    """The host of an ``opc.tcp://HOST:PORT`` URL; UserError for another form."""
    parsed = urlparse(url)
    if parsed.scheme != "opc.tcp" or not parsed.hostname or parsed.port is None:
        raise UserError(f"--opcua {url}: give an address as opc.tcp://HOST:PORT, e.g. opc.tcp://127.0.0.1:4840")
    return parsed.hostname


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is this machine's loopback."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def needs_security(url: str, users_file: str | Path | None) -> bool:
    """The address rule: True (encrypted, users) unless ``url`` is on loopback and no users file is given."""
    return users_file is not None or not is_loopback(endpoint_host(url))


# -- users ----------------------------------------------------------------------------------------------
def hash_password(password: str, salt: bytes | None = None) -> str:
    """``scrypt$n$r$p$SALT$HASH`` (hex) of ``password`` with a random 16-byte salt (or ``salt``)."""
    salt = os.urandom(16) if salt is None else salt
    n, r, p = SCRYPT
    digest = hashlib.scrypt(password.encode(), salt=salt, n=n, r=r, p=p, dklen=32)
    return f"scrypt${n}${r}${p}${salt.hex()}${digest.hex()}"


def check_password(password: str, stored: str) -> bool:
    """Whether ``password`` matches a :func:`hash_password` hash (constant-time compare)."""
    try:
        kind, n, r, p, salt, digest = stored.split("$")
        if kind != "scrypt":
            return False
        given = hashlib.scrypt(password.encode(), salt=bytes.fromhex(salt), n=int(n), r=int(r), p=int(p),
                               dklen=len(digest) // 2)
    except (ValueError, TypeError):
        return False
    return hmac.compare_digest(given.hex(), digest)


@dataclass(frozen=True)
class Account:
    name: str
    role: str
    password_hash: str


class UserFile:
    """The users of a server: a YAML file ``users: {NAME: {role: ROLE, password: HASH}}``.

    A file that cannot be used is a UserError naming the file, the user and the reason."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.accounts: dict[str, Account] = {}
        if self.path.exists():
            self._read()

    def _read(self) -> None:
        try:
            data = yaml.safe_load(self.path.read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise UserError(f"{self.path}: cannot read the users file: {exc}") from None
        users = data.get("users") if isinstance(data, dict) else None
        if not isinstance(users, dict):
            raise UserError(f"{self.path}: expected 'users: {{NAME: {{role: ..., password: ...}}}}'")
        for name, entry in users.items():
            if not isinstance(entry, dict) or entry.get("role") not in ROLES or not isinstance(entry.get("password"),
                                                                                                 str):
                raise UserError(f"{self.path}: users.{name}: expected role ({', '.join(ROLES)}) and password "
                                "(a hash written by pickcell serve --add-user)")
            if not entry["password"].startswith("scrypt$"):
                raise UserError(f"{self.path}: users.{name}.password: not a password hash (plain passwords are "
                                "refused; set it with pickcell serve --users FILE --add-user NAME)")
            self.accounts[str(name)] = Account(str(name), entry["role"], entry["password"])

    def add(self, name: str, role: str, password: str) -> None:
        """Add or replace user ``name`` and write the file (readable by its owner only)."""
        if role not in ROLES:
            raise UserError(f"--role {role}: expected one of {', '.join(ROLES)}")
        if not name or not password:
            raise UserError("a user needs a name and a non-empty password")
        self.accounts[name] = Account(name, role, hash_password(password))
        data = {"users": {a.name: {"role": a.role, "password": a.password_hash} for a in self.accounts.values()}}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text(yaml.safe_dump(data, sort_keys=True))
        self.path.chmod(0o600)

    def login(self, name: str | None, password: str | None) -> Account | None:
        """The account of ``name`` if ``password`` is its password, else None."""
        account = self.accounts.get(name or "")
        if account is None or password is None or not check_password(password, account.password_hash):
            return None
        return account


# -- certificates -------------------------------------------------------------------------------------
def make_certificate(cert_path: str | Path, key_path: str | Path, hostname: str | None = None) -> None:
    """Write a self-signed server certificate (DER) and its private key (PEM, owner-only) for
    :data:`APPLICATION_URI` on ``hostname`` (default this machine's name), valid for loopback too."""
    from asyncua.crypto.cert_gen import (
        dump_private_key_as_pem,
        generate_private_key,
        generate_self_signed_app_certificate,
    )
    from cryptography import x509
    from cryptography.hazmat.primitives.serialization import Encoding
    from cryptography.x509.oid import ExtendedKeyUsageOID

    hostname = hostname or socket.gethostname()
    key = generate_private_key()
    names = [x509.UniformResourceIdentifier(APPLICATION_URI), x509.DNSName(hostname), x509.DNSName("localhost"),
             x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]
    cert = generate_self_signed_app_certificate(key, "pickcell line server", {"organizationName": "pickcell"}, names,
                                                extended=[ExtendedKeyUsageOID.SERVER_AUTH], days=365)
    cert_path, key_path = Path(cert_path), Path(key_path)
    for path in (cert_path, key_path):
        path.parent.mkdir(parents=True, exist_ok=True)
    key_path.write_bytes(dump_private_key_as_pem(key))
    key_path.chmod(0o600)
    cert_path.write_bytes(cert.public_bytes(Encoding.DER))


# -- the OPC UA side --------------------------------------------------------------------------------------------
def opcua_access(users: UserFile | None):
    """(user manager, permission ruleset) for asyncua: with ``users`` None (a bench) every session may
    do everything; otherwise operators everything a session can, viewers and anonymous sessions only
    read, browse and subscribe (no Call, no Write)."""
    from asyncua import ua
    from asyncua.crypto.permission_rules import USER_TYPES, PermissionRuleset, User, UserRole

    commanding = {ua.NodeId(ua.ObjectIds.CallRequest_Encoding_DefaultBinary),
                  ua.NodeId(ua.ObjectIds.WriteRequest_Encoding_DefaultBinary)}
    everything = set(map(ua.NodeId, USER_TYPES))
    reading = everything - commanding

    class LineUsers:
        """Logs a session in from the users file: operators and viewers by password, anonymous without."""

        def get_user(self, iserver, username=None, password=None, certificate=None):
            if users is None:
                return User(role=UserRole.User, name=username or "bench")
            if not username:
                return User(role=UserRole.Anonymous, name=None)
            account = users.login(username, password)
            return None if account is None else User(role=UserRole.User, name=f"{account.role}:{account.name}")

    class LineRules(PermissionRuleset):
        """Operators (and everyone on a bench) may call and write; viewers and anonymous sessions may not."""

        def check_validity(self, user, action_type_id, body):
            if users is None or (user.name or "").startswith("operator:"):
                return action_type_id in everything
            return action_type_id in reading

    return LineUsers(), LineRules()
