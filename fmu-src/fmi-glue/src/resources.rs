//! The FMU's resources folder, where a model finds its files: FMI 2.0's
//! fmuResourceLocation is a URI (section 2.1.5, "file:" scheme, percent-encoded), FMI 3.0's
//! resourcePath a native path (section 2.3.1).

use std::path::PathBuf;

/// The folder a `file:` URI names (`file:///C:/x`, `file:/x`, `file://localhost/x`): its
/// path component, which ends at a query `?` or a fragment `#` (RFC 3986 section 3.3, which
/// FMI 2.0.5 section 2.1.5 cites), percent-decoded; `None` for another scheme, a remote host
/// or a name that is not UTF-8. Any file's URI reads the same way (a `path_file`).
pub fn folder_from_uri(uri: &str) -> Option<PathBuf> {
    let scheme = uri.get(..5).filter(|s| s.eq_ignore_ascii_case("file:"))?;
    let rest = &uri[scheme.len()..];
    let rest = rest.split(['?', '#']).next().unwrap_or_default();
    let path = if let Some(authority) = rest.strip_prefix("//") {
        // file://host/path: only an empty host or localhost is this machine
        let slash = authority.find('/')?;
        let (host, path) = authority.split_at(slash);
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        path
    } else {
        rest
    };
    let decoded = percent_decode(path)?;
    // file:///C:/x names C:/x on Windows
    let bytes = decoded.as_bytes();
    let drive =
        bytes.len() >= 3 && bytes[0] == b'/' && bytes[1].is_ascii_alphabetic() && bytes[2] == b':';
    Some(PathBuf::from(if drive { &decoded[1..] } else { &decoded[..] }))
}

fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_of_this_machine_name_their_folder_percent_decoded() {
        let p = |s: &str| folder_from_uri(s).map(|p| p.to_string_lossy().into_owned());
        assert_eq!(p("file:///tmp/a%20b/resources").as_deref(), Some("/tmp/a b/resources"));
        assert_eq!(p("file:/tmp/x").as_deref(), Some("/tmp/x"));
        assert_eq!(p("file://localhost/tmp/x").as_deref(), Some("/tmp/x"));
        assert_eq!(p("file:///C:/fmu/resources").as_deref(), Some("C:/fmu/resources"));
        assert_eq!(p("file:///t/%E2%82%AC").as_deref(), Some("/t/\u{20ac}"));
        // the path ends at a query or a fragment (RFC 3986 section 3.3); the scheme's case
        // is free (section 3.1)
        assert_eq!(p("file:///tmp/fmu/resources/?v=1").as_deref(), Some("/tmp/fmu/resources/"));
        assert_eq!(p("file:///tmp/fmu/resources#top").as_deref(), Some("/tmp/fmu/resources"));
        assert_eq!(p("FILE:///tmp/a%3Fb").as_deref(), Some("/tmp/a?b"));
        for refused in
            ["http://x/y", "file://server/share", "file:///bad%zz", "file:///%FF", "/tmp"]
        {
            assert_eq!(p(refused), None, "{refused}");
        }
    }
}
