# Optional for contributors (`pre-commit install`): the checks CI runs on the whole tree
# (scripts/test.sh), run here on the files a commit changes. clang-tidy needs build/ configured
# (build/compile_commands.json; for the command line's files, -DTRUNKFES_UNITY_CLI=OFF).
repos:
  - repo: local
    hooks:
      - id: clang-format
        name: clang-format (.clang-format)
        entry: clang-format --dry-run --Werror
        language: system
        files: ^(src|include|tools|python|tests|fuzz|runtime)/.*\.(cpp|hpp|c|h)$
      - id: clang-tidy
        name: clang-tidy (.clang-tidy, on build/compile_commands.json)
        entry: clang-tidy -p build --quiet --warnings-as-errors=*
        language: system
        files: ^(src|tools|python|runtime)/.*\.(cpp|c)$
