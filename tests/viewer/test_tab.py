"""Two browser tabs in headless Chromium: each selects its own motion, edits are shared."""

from __future__ import annotations

import pytest
from pageutil import (
    UPDATE_TIMEOUT_MS,
    choose_motion,
    open_tab,
    readout,
    shown,
    tab_of,
    type_in,
    wait_until,
    widget,
)
from playwright.sync_api import expect

from core.session import load

pytestmark = pytest.mark.browser


def test_each_tab_selects_its_own_motion_and_shares_the_edits(page, second_page, fresh):
    a, b = tab_of(page, fresh), tab_of(second_page, fresh)
    assert a is not b

    # tab A goes to transfer; tab B stays on approach, with its own readout and menu
    choose_motion(page, fresh, "transfer")
    wait_until(lambda: a.ctx.selected == "transfer", "transfer selected in tab A")
    assert b.ctx.selected == "approach"
    expect(readout(page, "E_total")).to_have_text(
        shown(fresh, "transfer", "E_total"), timeout=UPDATE_TIMEOUT_MS
    )
    expect(readout(page, "T_mov")).to_have_text(shown(fresh, "transfer", "T_mov"))
    approach_e = shown(fresh, "approach", "E_total")
    assert approach_e != shown(fresh, "transfer", "E_total")
    expect(readout(second_page, "E_total")).to_have_text(approach_e)
    expect(readout(second_page, "T_mov")).to_have_text(shown(fresh, "approach", "T_mov"))
    expect(widget(page, a.motion.menu).first).to_have_value("transfer")
    expect(widget(second_page, b.motion.menu).first).to_have_value("approach")
    # each tab's scene brightens its own motion's path
    assert a.scene.selected == "transfer" and b.scene.selected == "approach"

    # an edit in tab A is the program's: in the store, and in tab B once it looks
    type_in(page, a.motion.vel_text, "40")
    wait_until(lambda: fresh.store.program.motion("transfer").vel == 40.0, "transfer at 40 %")
    transfer_e = shown(fresh, "transfer", "E_total")
    expect(readout(page, "E_total")).to_have_text(transfer_e, timeout=UPDATE_TIMEOUT_MS)
    expect(readout(second_page, "E_total")).to_have_text(approach_e)  # B still on approach
    assert a.ctx.selected == "transfer" and b.ctx.selected == "approach"
    choose_motion(second_page, fresh, "transfer")
    wait_until(lambda: b.ctx.selected == "transfer", "transfer selected in tab B")
    expect(widget(second_page, b.motion.vel_text)).to_have_value("40", timeout=UPDATE_TIMEOUT_MS)
    expect(readout(second_page, "E_total")).to_have_text(transfer_e, timeout=UPDATE_TIMEOUT_MS)

    # and B's undo is A's too: one history for both tabs
    second_page.get_by_role("button", name="Undo").click()
    wait_until(lambda: fresh.store.program.motion("transfer").vel == 100.0, "undone")
    expect(widget(page, a.motion.vel_text)).to_have_value("100", timeout=UPDATE_TIMEOUT_MS)

    # a program opened in tab A shows in tab B's File tab, with where saves go
    demo = fresh.shared.path
    copy = demo.with_name("demo_copy.toml")
    copy.write_bytes(demo.read_bytes())
    a.ctx.open(load(copy), a.ctx.robot, copy)
    open_tab(second_page, "File")
    expect(second_page.get_by_text("working on demo_copy.toml", exact=False)).to_be_visible(
        timeout=UPDATE_TIMEOUT_MS
    )
    expect(widget(second_page, b.file.file).first).to_have_value("demo_copy.toml")
    a.ctx.open(load(demo), a.ctx.robot, demo)
    expect(second_page.get_by_text("working on demo.toml", exact=False)).to_be_visible(
        timeout=UPDATE_TIMEOUT_MS
    )
    choose_motion(page, fresh, "transfer")
    wait_until(lambda: a.ctx.selected == "transfer", "transfer selected again in tab A")

    # a tab that closes leaves the store: no more updates go to it
    listeners = [f for added in b._listeners.values() for f in added]
    assert listeners and all(f in fresh.store.on_program + fresh.store.on_snapshot
                             + fresh.store.on_error + fresh.store.on_history
                             for f in listeners)  # fmt: skip
    second_page.context.close()
    wait_until(lambda: b.client.client_id not in fresh.tabs, "tab B gone")
    everyone = fresh.store.on_program + fresh.store.on_snapshot + fresh.store.on_error
    assert not any(f in everyone + fresh.store.on_history for f in listeners)
    assert fresh.shared.tabs == [a.ctx]
    type_in(page, a.motion.vel_text, "50")
    wait_until(lambda: fresh.store.program.motion("transfer").vel == 50.0, "transfer at 50 %")
    expect(readout(page, "E_total")).to_have_text(
        shown(fresh, "transfer", "E_total"), timeout=UPDATE_TIMEOUT_MS
    )
