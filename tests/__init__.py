"""The hydroverify test suite (a regular package, so that a stray top-level ``tests``
package installed by a dependency, e.g. ewah_bool_utils, cannot shadow it)."""
