pub fn write_emits(
    _: &[crate::eval::Emit],
    _: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, crate::diag::Diagnostic> {
    Ok(vec![])
}
pub fn render_file(
    _: &std::path::Path,
    _: &std::path::Path,
    _: Option<&str>,
    _: u32,
) -> Result<(), Vec<crate::diag::Diagnostic>> {
    Ok(())
}
