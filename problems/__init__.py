"""optsing_problems: the mechanisms that ship with optsing, declared through its public API.

Each module declares one mechanism and registers its factory under the entry-point
group ``optsing.mechanisms`` (see ``pyproject.toml``), exactly as a user's own
package would.
"""
