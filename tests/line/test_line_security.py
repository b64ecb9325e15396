"""The address rule, users and their hashed passwords, and the serve command's refusals (no server)."""

from __future__ import annotations

import pytest

from cell.cli import main
from cell.errors import UserError
from cell.line.security import UserFile, check_password, hash_password, is_loopback, needs_security


def test_the_address_rule():
    assert not needs_security("opc.tcp://127.0.0.1:4840", None)
    assert not needs_security("opc.tcp://127.0.0.7:4840", None)
    assert not needs_security("opc.tcp://localhost:4840", None)
    assert not needs_security("opc.tcp://[::1]:4840", None)
    assert needs_security("opc.tcp://127.0.0.1:4840", "users.yaml")
    for url in ("opc.tcp://0.0.0.0:4840", "opc.tcp://192.168.1.20:4840", "opc.tcp://cell-7.plant:4840"):
        assert needs_security(url, None), url
    assert is_loopback("127.255.0.1") and not is_loopback("10.0.0.1")
    for bad in ("http://127.0.0.1:4840", "opc.tcp://127.0.0.1", "127.0.0.1:4840"):
        with pytest.raises(UserError, match="opc.tcp://HOST:PORT"):
            needs_security(bad, None)


def test_passwords_are_salted_scrypt_hashes():
    first, second = hash_password("s3cret"), hash_password("s3cret")
    assert first != second and first.startswith("scrypt$") and "s3cret" not in first
    assert check_password("s3cret", first) and not check_password("s3cret!", first)
    assert not check_password("s3cret", "plain") and not check_password("x", "scrypt$1$2$3$zz$yy")


def test_a_users_file_holds_roles_and_hashes_and_refuses_plain_passwords(tmp_path):
    path = tmp_path / "users.yaml"
    users = UserFile(path)
    users.add("ops", "operator", "s3cret")
    users.add("eve", "viewer", "look")
    again = UserFile(path)
    assert again.login("ops", "s3cret").role == "operator" and again.login("eve", "look").role == "viewer"
    assert again.login("ops", "look") is None and again.login("nobody", "x") is None
    assert (path.stat().st_mode & 0o777) == 0o600
    with pytest.raises(UserError, match="--role"):
        users.add("x", "admin", "pw")
    path.write_text("users: {mallory: {role: operator, password: hunter2}}\n")
    with pytest.raises(UserError, match="plain passwords are refused"):
        UserFile(path)
    path.write_text("users: {mallory: {role: root, password: 'scrypt$'}}\n")
    with pytest.raises(UserError, match="users.mallory"):
        UserFile(path)


def test_serve_refuses_a_plant_address_without_users_and_a_missing_certificate(tmp_path, capsys):
    assert main(["serve", "scenarios/line/toy_blocks.yaml", "--opcua", "opc.tcp://0.0.0.0:4840"]) == 2
    assert "not a loopback address: give --users FILE" in capsys.readouterr().err
    users = tmp_path / "users.yaml"
    UserFile(users).add("ops", "operator", "pw")
    assert main(["serve", "scenarios/line/toy_blocks.yaml", "--users", str(users), "--certificate",
                 str(tmp_path / "none.der")]) == 2
    assert "--make-certificate" in capsys.readouterr().err
    assert main(["serve"]) == 2
